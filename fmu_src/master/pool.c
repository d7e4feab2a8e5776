/* pool.c: the child processes of pool.h. The parent hands each child the index of a run
   on its socket and the child answers with the same index once the run's results are in
   the shared memory, so that the parent always knows which run each child is in: a
   child's death or a run past its deadline is that run's failure, the runs handed to it
   after that one go to another child. The parent sleeps in poll() on the sockets until an
   answer, a child's end (its socket closes) or the earliest deadline. */
#ifndef _WIN32
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE                 /* MAP_ANONYMOUS (glibc) */

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "master.h"
#include "pool.h"

#define DEPTH 2         /* runs a child holds: the next one waits in its socket, so that it
                           does not wait for the parent between two runs */
#define WAKE 0.1        /* s, the longest the parent sleeps: a grandchild an FMU forked may
                           hold a child's socket open after the child's end */
#ifndef MSG_NOSIGNAL
#define MSG_NOSIGNAL 0  /* (macOS: SO_NOSIGPIPE on the socket instead) */
#endif

typedef struct {                /* in shared memory: */
    volatile int where[2];      /* the unit and the call the child is in (written at each
                                   FMI call) */
    char line[64 - 2 * sizeof(int)];    /* a cache line each: no two children write one */
} Slot;

typedef struct {
    pid_t pid;                  /* 0: no child */
    int fd;                     /* the parent's end of its socket */
    long queue[DEPTH];          /* the runs handed to it; queue[0] is the one it is in */
    int queued;
    double started;             /* when it began queue[0] (monotonic s) */
    int leaving;                /* it said it leaves after its last answer */
    int gone;                   /* its socket is closed: it has ended */
    unsigned char got[sizeof(long)];    /* the bytes of an answer read so far */
    size_t have;
} Child;

struct FxmPool {
    pid_t owner;                /* the process that made it */
    int p;
    FxmJob job;
    FxmWhere where;
    void *ctx;
    unsigned char *shared;      /* p Slots (64 bytes each), then the caller's bytes */
    size_t size, bytes;
    Child child[FXM_MAX_PROCESSES];
};

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static Slot *slot(FxmPool *pool, int k) { return (Slot *)pool->shared + k; }

FxmPool *fxm_pool_new(int p, size_t bytes, FxmJob job, FxmWhere where, void *ctx)
{
    FxmPool *pool;
    if (p < 1 || p > FXM_MAX_PROCESSES || (pool = calloc(1, sizeof *pool)) == NULL)
        return NULL;
    pool->owner = getpid();
    pool->p = p;
    pool->job = job;
    pool->where = where;
    pool->ctx = ctx;
    pool->bytes = bytes;
    pool->size = (size_t)p * sizeof(Slot) + bytes;
    pool->shared = mmap(NULL, pool->size, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS,
                        -1, 0);
    if (pool->shared == MAP_FAILED) {
        free(pool);
        return NULL;
    }
    return pool;
}

int fxm_pool_fits(const FxmPool *pool, int p, size_t bytes)
{
    return pool != NULL && pool->owner == getpid() && pool->p == p && pool->bytes >= bytes;
}

void *fxm_pool_memory(FxmPool *pool) { return (Slot *)pool->shared + pool->p; }

/* -- a child ---------------------------------------------------------------------------------- */
static int read_long(int fd, long *v)
{
    unsigned char *to = (unsigned char *)v;
    size_t have = 0;
    while (have < sizeof *v) {
        ssize_t n = read(fd, to + have, sizeof *v - have);
        if (n > 0)
            have += (size_t)n;
        else if (n == 0 || errno != EINTR)
            return 0;
    }
    return 1;
}

/* Child k: answers each run it is handed, until its socket closes (the pool is freed, or
   its parent ended) or a run says its copy may be broken. Leaves without cleanup. */
static void serve(FxmPool *pool, int k, int fd)
{
    volatile int *where = slot(pool, k)->where;
    long i;
    /* the signal of a fault ends it at once (no host's handler, e.g. Python's faulthandler,
       in the copy of its process) */
    signal(SIGSEGV, SIG_DFL);
    signal(SIGBUS, SIG_DFL);
    signal(SIGFPE, SIG_DFL);
    signal(SIGILL, SIG_DFL);
    signal(SIGABRT, SIG_DFL);
    signal(SIGPIPE, SIG_DFL);
    while (read_long(fd, &i)) {
        int broken;
        long answer;
        ssize_t n;
        where[0] = where[1] = -1;
        broken = pool->job(pool->ctx, i, where);
        answer = broken ? -1 - i : i;
        do
            n = write(fd, &answer, sizeof answer);
        while (n < 0 && errno == EINTR);
        if (n != (ssize_t)sizeof answer || broken)
            break;
    }
    _exit(0);
}

static int start(FxmPool *pool, int k, char *why, size_t why_size)
{
    Child *c = &pool->child[k];
    int sv[2], j;
    pid_t pid;
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) {
        snprintf(why, why_size, "socketpair failed: %s", strerror(errno));
        return -1;
    }
    fcntl(sv[0], F_SETFD, FD_CLOEXEC);      /* no program a host starts holds it */
#ifdef SO_NOSIGPIPE
    { int one = 1; setsockopt(sv[0], SOL_SOCKET, SO_NOSIGPIPE, &one, sizeof one); }
#endif
    slot(pool, k)->where[0] = slot(pool, k)->where[1] = -1;
    fflush(NULL);
    pid = fork();
    if (pid < 0) {
        snprintf(why, why_size, "fork failed: %s", strerror(errno));
        close(sv[0]);
        close(sv[1]);
        return -1;
    }
    if (pid == 0) {
        close(sv[0]);
        for (j = 0; j < pool->p; j++)       /* the other children's ends: not this one's */
            if (pool->child[j].pid > 0)
                close(pool->child[j].fd);
        serve(pool, k, sv[1]);
    }
    close(sv[1]);
    memset(c, 0, sizeof *c);
    c->pid = pid;
    c->fd = sv[0];
    return 0;
}

/* -- the parent ------------------------------------------------------------------------------- */
typedef struct {                /* one batch as the parent sees it */
    long n_runs, next;          /* next: the first run not handed out yet */
    long back[FXM_MAX_PROCESSES * DEPTH];   /* runs handed back (their child left first) */
    int n_back;
    long done;
    int *status;
    char *messages;
    size_t message_size;
} Runs;

static int has_work(const Runs *r) { return r->n_back > 0 || r->next < r->n_runs; }

static long take(Runs *r) { return r->n_back > 0 ? r->back[--r->n_back] : r->next++; }

static void finish(Child *c, int leaving, double t)
{
    memmove(c->queue, c->queue + 1, (size_t)(c->queued - 1) * sizeof c->queue[0]);
    c->queued--;
    c->started = t;
    c->leaving = leaving;
}

/* The answers child k has sent (non-blocking). Returns 0 once its socket is closed. */
static int answers(FxmPool *pool, int k, Runs *r)
{
    Child *c = &pool->child[k];
    for (;;) {
        ssize_t n = recv(c->fd, c->got + c->have, sizeof c->got - c->have, MSG_DONTWAIT);
        long i;
        if (n == 0)
            return 0;
        if (n < 0)
            return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
        c->have += (size_t)n;
        if (c->have < sizeof c->got)
            continue;
        c->have = 0;
        memcpy(&i, c->got, sizeof i);
        if (c->queued > 0) {
            r->done++;
            finish(c, i < 0, now());
        }
    }
}

/* Child k has ended: the run it was in fails with `code` (0: none) and the message
   text + " in <where>" + tail; the other runs it held go back. */
static void ended(FxmPool *pool, int k, Runs *r, int code, const char *text, const char *tail)
{
    Child *c = &pool->child[k];
    int j;
    if (code != 0 && c->queued > 0) {
        long cur = c->queue[0];
        char place[300];
        int where[2];
        where[0] = slot(pool, k)->where[0];
        where[1] = slot(pool, k)->where[1];
        pool->where(pool->ctx, where, place, sizeof place);
        r->status[cur] = code;
        snprintf(r->messages + (size_t)cur * r->message_size, r->message_size, "%s%s%s",
                 text, place, tail);
        r->done++;
        finish(c, 0, 0.0);
    }
    for (j = 0; j < c->queued; j++)
        r->back[r->n_back++] = c->queue[j];
    close(c->fd);
    memset(c, 0, sizeof *c);
}

/* Child k died (wstatus): in the run it was in, unless it had said it leaves. */
static void died(FxmPool *pool, int k, Runs *r, int wstatus)
{
    char text[200];
    if (WIFSIGNALED(wstatus))
        snprintf(text, sizeof text, "the run's process was killed by signal %d (%s)",
                 WTERMSIG(wstatus), strsignal(WTERMSIG(wstatus)));
    else
        snprintf(text, sizeof text, "the run's process exited with status %d",
                 WEXITSTATUS(wstatus));
    ended(pool, k, r, pool->child[k].leaving ? 0 : FXM_CRASHED, text, "");
}

/* Child k's run queue[0] outlived `limit`: the child is stopped, and the run fails unless
   its answer came before the stop (then the run after it, just begun, goes back). */
static void stop(FxmPool *pool, int k, Runs *r, double limit)
{
    Child *c = &pool->child[k];
    long cur = c->queue[0];
    char text[200];
    kill(c->pid, SIGKILL);
    waitpid(c->pid, NULL, 0);
    answers(pool, k, r);
    snprintf(text, sizeof text, "the run outlived its limit of %g s", limit);
    ended(pool, k, r, c->queued > 0 && c->queue[0] == cur ? FXM_TIMEOUT : 0, text,
          " and was stopped");
}

/* Hands child k run i. Returns 0 when its socket is gone (the child ended). */
static int hand(FxmPool *pool, int k, long i)
{
    Child *c = &pool->child[k];
    ssize_t n;
    do
        n = send(c->fd, &i, sizeof i, MSG_NOSIGNAL);
    while (n < 0 && errno == EINTR);
    if (n != (ssize_t)sizeof i)
        return 0;
    if (c->queued == 0)
        c->started = now();
    c->queue[c->queued++] = i;
    return 1;
}

int fxm_pool_run(FxmPool *pool, long n_runs, double limit, int *status, char *messages,
                 size_t message_size, char *why, size_t why_size)
{
    Runs r;
    long i;
    int k;
    double look = now() + WAKE;     /* when the parent next looks for children that ended */
    memset(&r, 0, sizeof r);
    r.n_runs = n_runs;
    r.status = status;
    r.messages = messages;
    r.message_size = message_size;
    for (i = 0; i < n_runs; i++)
        status[i] = -1;
    while (r.done < n_runs) {
        struct pollfd ends[FXM_MAX_PROCESSES];
        int who[FXM_MAX_PROCESSES], n = 0, woken, looking;
        double wait = WAKE, t;
        for (k = 0; k < pool->p; k++) {
            Child *c = &pool->child[k];
            while (c->queued < DEPTH && !c->leaving && !c->gone && has_work(&r)) {
                if (c->pid == 0 && start(pool, k, why, why_size) != 0)
                    return -1;
                i = take(&r);
                if (!hand(pool, k, i)) {
                    r.back[r.n_back++] = i;
                    c->gone = 1;        /* reaped below */
                    break;
                }
            }
            if (c->pid == 0)
                continue;
            ends[n].fd = c->fd;
            ends[n].events = POLLIN;
            ends[n].revents = 0;
            who[n++] = k;
            if (limit > 0.0 && c->queued > 0) {
                double left = c->started + limit - now();
                wait = left < wait ? left : wait;
            }
        }
        woken = poll(ends, (nfds_t)n, wait <= 0.0 ? 0 : (int)(wait * 1e3) + 1);
        t = now();
        looking = woken == 0 || t >= look;
        if (looking)
            look = t + WAKE;
        for (k = 0; k < n; k++) {
            Child *c = &pool->child[who[k]];
            int open = 1, wstatus = 0;
            if (ends[k].revents != 0)
                open = answers(pool, who[k], &r);
            if (!open || c->gone || c->leaving || looking) {
                /* its socket's end: the child is past its memory's teardown */
                pid_t w = waitpid(c->pid, &wstatus, open ? WNOHANG : 0);
                if (w == c->pid) {
                    answers(pool, who[k], &r);
                    died(pool, who[k], &r, wstatus);
                    continue;
                }
            }
            if (limit > 0.0 && c->queued > 0 && t - c->started > limit)
                stop(pool, who[k], &r, limit);
        }
    }
    return 0;
}

void fxm_pool_free(FxmPool *pool)
{
    int k;
    if (pool == NULL)
        return;
    for (k = 0; k < pool->p; k++) {
        Child *c = &pool->child[k];
        if (c->pid == 0)
            continue;
        close(c->fd);
        /* killed: a child of another pool, forked later, holds a copy of this end of the
           socket, so that its close is no end of the socket for this child */
        if (pool->owner == getpid()) {
            kill(c->pid, SIGKILL);
            waitpid(c->pid, NULL, 0);
        }
    }
    munmap(pool->shared, pool->size);
    free(pool);
}
#else
typedef int fxm_no_pool;     /* Windows: no pool (ISO C has no empty file) */
#endif
