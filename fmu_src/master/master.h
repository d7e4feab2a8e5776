/* master.h: a fixed-step co-simulation master in C99 for any system of native co-simulation
   FMUs (FMI 2.0 and 3.0): the engine `--engine cmaster` (fxsmc.engines.cmaster) calls it
   through ctypes.

   Python reads the SSP and hands the master a plan: the FMUs' libraries, each unit's output
   value references, each input's value reference and source (a unit and the index of one
   of its outputs), the inputs an output depends on directly (the feedthrough inputs), the
   stepping order and kind (Gauss-Seidel in that order, or Jacobi), the trace columns (a
   unit and an output index each, read before or after its step) and the watched columns.
   Each run gets its start values (value reference, type, value, per unit) and writes its
   trace rows into the caller's buffer; it is the loop of fxsmc.engines.fmpy_master._loop,
   call for call on the FMUs' values, so that its traces equal that master's bit for bit.

   All state is in the FxmMaster the caller holds: several masters in one process are
   independent. The FMUs are instantiated once (fxm_unit); every run after the first resets
   them (fmi2Reset / fmi3Reset) and initializes them again. Every FMI status is checked: a
   failure returns FXM_FMU with a one-line message (fxm_message), never a crash of ours. */
#ifndef FXSMC_MASTER_H
#define FXSMC_MASTER_H

#include <stddef.h>

typedef struct FxmMaster FxmMaster;

#define FXM_MAX_PROCESSES 64   /* child processes of one fxm_run_batch */

enum {
    FXM_OK = 0,
    FXM_FMU = 1,          /* an FMU returned an error status, or a library/symbol is missing */
    FXM_DIVERGED = 2,     /* a watched column reached 1e12 or is not finite */
    FXM_USAGE = 3,        /* the plan is inconsistent (an index out of range, no memory) */
    FXM_CRASHED = 4,      /* fxm_run_batch: the run's process died (a signal, an exit) */
    FXM_TIMEOUT = 5       /* fxm_run_batch: the run outlived its time limit */
};

/* The types of start values. */
enum { FXM_REAL = 0, FXM_INTEGER = 1, FXM_BOOLEAN = 2 };

/* A master of n_units units; NULL when out of memory. */
FxmMaster *fxm_new(int n_units);
void fxm_free(FxmMaster *m);
/* The message of the last call that did not return FXM_OK. */
const char *fxm_message(const FxmMaster *m);
/* The API version of this library (Python checks it). */
int fxm_version(void);

/* Unit i: load its library (an FMU's binaries/<platform>/<model identifier>.so) and
   instantiate it as a co-simulation slave named `name`; token is the FMI 2.0 GUID or the
   FMI 3.0 instantiation token, resources the FMI 2.0 resource URI or the FMI 3.0
   resource path (may be NULL). */
int fxm_unit(FxmMaster *m, int i, const char *library, int fmi_version, const char *name,
             const char *token, const char *resources);
/* Unit i's outputs: read after each of its steps, in this order (the trace's and the
   connections' indices refer to it). */
int fxm_outputs(FxmMaster *m, int i, int n, const unsigned *vr);
/* Unit i's inputs: input j (value reference vr[j]) takes output src_index[j] of unit
   src_unit[j]; feedthrough[j] != 0 when some output of unit i depends on it directly. */
int fxm_inputs(FxmMaster *m, int i, int n, const unsigned *vr, const int *src_unit,
               const int *src_index, const int *feedthrough);
/* The order the units step in (every unit once), Jacobi (1) or Gauss-Seidel (0), and for
   each unit whether its traced outputs are read after its step at t_k (1) or before (0). */
int fxm_order(FxmMaster *m, const int *order, int jacobi, const int *after);
/* The trace columns after time: column j is output index[j] of unit unit[j]; the watched
   columns (indices into those columns, in the order they are checked). */
int fxm_trace(FxmMaster *m, int n_cols, const int *unit, const int *index, int n_watch,
              const int *watch);

/* One run of n_steps steps of size h from t = 0: the start values (n_starts of them: unit,
   type FXM_REAL/INTEGER/BOOLEAN, value reference, value) applied in initialization mode
   in that order, unit by unit in unit order; rows receives (n_steps + 1) rows of
   1 + n_cols doubles (time first). FXM_DIVERGED: *bad_row and *bad_col (an index of the
   columns after time) say where; the rows before it are written. */
int fxm_run(FxmMaster *m, int n_starts, const int *s_unit, const int *s_type,
            const unsigned *s_vr, const double *s_value, double h, long n_steps,
            double *rows, long *bad_row, int *bad_col);
/* A function fxm_run calls with (k, n_steps) at every tenth of a run (NULL: none; the runs
   of fxm_run_batch call none). */
typedef void (*FxmProgress)(long k, long n_steps);
void fxm_progress(FxmMaster *m, FxmProgress progress);

/* The metrics of fxsmc.results.metrics.compute, bit for bit (numpy's pairwise sums), of
   n_inst FixedTimeSMC instances of a trace `rows` of n_rows rows of 1 + n_cols doubles
   (as fxm_run writes them; FXM_USAGE for a column out of range):
   instance j's columns e1, u, S are cols[3j..3j+2] (indices of the columns after time),
   its S band sigma[j]; out receives per instance IAE, ISE, peak |u|, TV(u), the settling
   time into each of the n_bands bands (NaN: it ends outside) and the reach time of
   |S| <= sigma. work: n_rows doubles of scratch. */
int fxm_metrics(const double *rows, long n_rows, int n_cols, int n_inst, const int *cols,
                const double *sigma, int n_bands, const double *bands, double *work,
                double *out);
/* fxsmc.results.metrics.d_error_rms of the columns d and d_hat (indices after time). */
double fxm_rms_error(const double *rows, long n_rows, int n_cols, int d, int d_hat,
                     double scale, double *work);
/* n_runs runs and their metrics (fxm_metrics), one status per run (FXM_OK, FXM_FMU,
   FXM_DIVERGED, FXM_CRASHED, FXM_TIMEOUT) and a message per run (message_size bytes each):
   run i's start values are entries run_starts[i] .. run_starts[i + 1] - 1 of the s_ arrays,
   its instances' S bands sigma[i * n_inst ..], its d_error_rms scale rms_scale[i] (when
   rms_d >= 0); out receives per run n_inst * (5 + n_bands) metrics, d_error_rms, and for a
   divergence its row, column and value. isolate > 0 (POSIX): the runs go in that many
   child processes at once (at most FXM_MAX_PROCESSES; pool.h), each child taking the next
   run not yet handed out, so that a run that crashes its process or outlives `limit` s
   (> 0) fails alone and a fresh child goes on with the runs after it; the children stay
   for the master's next batch, until fxm_free or a change of its plan. isolate 0 runs
   them in this process, where a run that fails in an FMU ends the batch (the later runs:
   FXM_USAGE, "not run"). Returns FXM_OK, or FXM_USAGE. */
int fxm_run_batch(FxmMaster *m, int n_runs, const int *run_starts, const int *s_unit,
                  const int *s_type, const unsigned *s_vr, const double *s_value, double h,
                  long n_steps, int n_inst, const int *cols, const double *sigma, int n_bands,
                  const double *bands, int rms_d, int rms_d_hat, const double *rms_scale,
                  double limit, int isolate, double *out, int *status, char *messages,
                  size_t message_size);
/* np.sum of n doubles, bit for bit (numpy's pairwise summation). */
double fxm_sum(const double *x, long n);
/* The rows of a C-order array of n_rows x n_cols doubles as CSV text into buf (size bytes):
   each value as Python's repr writes it (shortest.h: the fewest digits that read back as the
   same double; "nan" for every NaN), "," between values, "\n" after each row, no
   terminating NUL. FXM_CSV_WIDTH bytes per value always suffice (FXM_SHORTEST_MAX and the
   separator). Returns the bytes written, or -1 when they do not fit. */
#define FXM_CSV_WIDTH 25
long fxm_csv(const double *data, long n_rows, int n_cols, char *buf, size_t size);

#endif
