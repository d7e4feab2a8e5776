#!/usr/bin/env bash
# Validate the controller FMU in the closed loop against the golden traces, as a user's CI
# would after changing it (docs/ci-validation.md explains each step). Usage:
#   .ci/validate.sh [WORKDIR]        (default build/ci; needs fxsmc installed with the
#                                     libcosim and ecos extras: pip install '.[libcosim,ecos]')
# To validate your own FixedTimeSMC.fmu, put it in WORKDIR/ssp/resources/ after step 2.
set -euo pipefail
work=${1:-build/ci}
refs=tests/reference
# every scenario has a golden trace and a parameter set of the SSP
sets=$(python -c "from fxsmc import scenarios; print(' '.join(scenarios.SCENARIOS))")

# 1. Build the FMUs and the SSP; check FMI compliance.
fxsmc build --out "$work/out" > /dev/null
for f in "$work"/out/*.fmu; do fmpy validate "$f"; done

# 2. Unpack the SSP: the engines read the folder, so an FMU can be swapped in here.
rm -rf "$work/ssp" && mkdir -p "$work/ssp"
python -m zipfile -e "$work/out/ClosedLoop.ssp" "$work/ssp"

# OMSimulator, if this machine has it (required under CI=true).
if python -c "from fxsmc.engines import omsimulator; omsimulator.find()" 2>/dev/null; then
  oms=yes
elif [ "${CI:-}" = true ]; then
  python -c "from fxsmc.engines import omsimulator; omsimulator.find()"   # says where it looked
  exit 1
else
  oms=no; echo "validate.sh: OMSimulator not found, its step is skipped"
fi

for set in $sets; do
  # 3. Gauss-Seidel (our fmpy master): the golden trace to rounding.
  fxsmc simulate --ssp "$work/ssp" --parameter-set "$set" --engine fmpy --out "$work/fmpy/$set"
  fxsmc validate "$work/fmpy/$set/trace.csv" --reference "$refs/$set.csv" \
    --tolerances "$refs/tolerances-gauss-seidel.json"

  # 4. Jacobi (libcosim, Ecos, OMSimulator): u acts one step later; the one-step delay's
  #    tolerances, per signal, in one file.
  engines="libcosim ecos"
  [ "$oms" = yes ] && engines="$engines omsimulator"
  for engine in $engines; do
    fxsmc simulate --ssp "$work/ssp" --parameter-set "$set" --engine "$engine" \
      --out "$work/$engine/$set"
    fxsmc validate "$work/$engine/$set/trace.csv" --reference "$refs/$set.csv" \
      --tolerances "$refs/tolerances-jacobi.json"
  done
done

# 5. The FMI cross-check submission, checked by fmpy's checker.
fxsmc crosscheck --out "$work/crosscheck" > /dev/null
python -m fmpy.cross_check.validate_vendor_repo "$work/crosscheck"
echo "validate.sh: all checks passed"
