/* A double as the shortest text that reads back as the same double: the bytes of Python's
   repr(float), so that a trace CSV written here is the file Python would write, at a tenth
   of printf("%.17g")'s cost (shortest.c says how). */
#ifndef FXSMC_SHORTEST_H
#define FXSMC_SHORTEST_H

/* The longest text fxm_shortest writes: "-2.2250738585072014e-308" (a sign, 17 digits, the
   point, "e-308"): 24 bytes; fixed notation's longest, "-0.00011234567890123456", has 23. */
#define FXM_SHORTEST_MAX 24

/* Writes x into out (at least FXM_SHORTEST_MAX bytes; no terminating NUL) as repr(x) does:
   the fewest significant digits that read back as x (of those, the closest to x; of two
   equally close, the even one); fixed notation for a decimal exponent in [-4, 16) with
   ".0" after an integral value ("123.0", "0.0001", "-0.0"), else "d.ddde+XX" with at least
   two exponent digits ("1e+16", "1e-05", "5e-324"); "inf", "-inf", and "nan" for every NaN.
   Returns the number of bytes written. */
int fxm_shortest(double x, char *out);

#endif
