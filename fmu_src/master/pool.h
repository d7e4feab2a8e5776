/* pool.h: the child processes of fxm_run_batch (POSIX: fork). Each child runs the runs it
   is handed one by one on its copy of the caller's process, so that a run that crashes its
   process or outlives its time limit fails alone. The children outlive a batch: the next
   batch costs no fork, only a message a run each way on a socket. A run's inputs and
   results live in memory the pool shares with its children (fxm_pool_memory); a child
   that leaves (a crash, a run whose job says its copy may be broken) is replaced by a
   fresh fork of the caller, whose copy is as it was.

   On Windows (no fork) there is no pool: master.c runs the batch in the caller's process. */
#ifndef FXSMC_POOL_H
#define FXSMC_POOL_H
#ifndef _WIN32

#include <stddef.h>

typedef struct FxmPool FxmPool;

/* Run i of the current batch, in a child: writes its results (its status among them) into
   the shared memory; where[0..1] say where it is, for the message of a crash. Returns
   nonzero when the child's copy may be broken: the child then leaves after this run. */
typedef int (*FxmJob)(void *ctx, long i, volatile int *where);
/* The text of a child's last where[0..1] (e.g. " in msd's doStep"), for a failed run's
   message. */
typedef void (*FxmWhere)(void *ctx, const int *where, char *text, size_t size);

/* A pool of up to p children (forked as they are needed) that run job(ctx, i, where), and
   `bytes` of shared memory for the caller; NULL when the memory cannot be mapped. */
FxmPool *fxm_pool_new(int p, size_t bytes, FxmJob job, FxmWhere where, void *ctx);
/* The children leave and the memory is unmapped. In a process forked from the pool's
   (which must not use it) only the copy's descriptors and memory are released. */
void fxm_pool_free(FxmPool *pool);
/* The pool can run a batch of `p` children and `bytes` here: it was made by this process
   with p children and at least that memory. */
int fxm_pool_fits(const FxmPool *pool, int p, size_t bytes);
void *fxm_pool_memory(FxmPool *pool);

/* Runs 0 .. n_runs - 1 of a batch whose inputs the caller wrote into the shared memory,
   each on the first child free (at most DEPTH ahead each). status[i] and messages[i]
   (message_size bytes each) are in the shared memory: the job writes them, and the pool
   writes FXM_CRASHED for a run whose child died in it and FXM_TIMEOUT for one that outlived
   `limit` s (> 0; 0: none) and was killed, each with its message. Returns 0, or -1 with
   the reason in why when a child could not be started. */
int fxm_pool_run(FxmPool *pool, long n_runs, double limit, int *status, char *messages,
                 size_t message_size, char *why, size_t why_size);

#endif
#endif
