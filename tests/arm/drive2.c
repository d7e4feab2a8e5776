/* drive2.c: tests/arm/drive.c over the arm's FMI 2.0 binaries (tests/test_platforms.py). */
#define FX_DRIVE_FMI2
#include "drive.c"
