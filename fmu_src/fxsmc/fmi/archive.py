"""Reproducible zip archives (FMUs, the SSP): the same files give the same bytes, whenever
and wherever they are packed, so that two builds of the wheel are identical."""
import os
import zipfile

DATE = (1980, 1, 1, 0, 0, 0)            # zip's earliest date: no build time in an archive


def entry(name, date=DATE):
    """A ZipInfo with a fixed date, a fixed mode and compression."""
    info = zipfile.ZipInfo(name, date_time=date)
    info.external_attr = 0o644 << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    return info


def write(path, files):
    """The zip `path` of {name: bytes}: sorted names, fixed dates and modes."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(files):
            z.writestr(entry(name), files[name])
    return path


def repack(path):
    """Rewrite the zip `path` reproducibly (pythonfmu's FmuBuilder writes file mtimes and
    the time of the build); its files and their bytes stay as they were."""
    with zipfile.ZipFile(path) as z:
        files = {i.filename: z.read(i) for i in z.infolist() if not i.is_dir()}
    partial = f"{path}.{os.getpid()}.partial"
    write(partial, files)
    os.replace(partial, path)
    return path
