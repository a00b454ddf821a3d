/* Interposes the C allocator, the usual blocking calls and syscall() in the realtime-safety
 * test and counts the calls made inside a tick (ttbot_rt_in_tick()). Symbols defined in the
 * executable take precedence over libc's for every library of the process (MuJoCo, LCM, and
 * libstdc++'s operator new, which calls malloc), so nothing inside a tick escapes the count.
 *
 * syscall() is how code reaches the kernel without a libc wrapper (AsyncStage's futex): every
 * call in a tick counts in ttbot_test_tick_syscalls, and the blocking ones (futex waits, sleeps,
 * waits for I/O, signals or children: blocking_syscall below) as blocking calls, except a futex
 * wait inside an common::LockStepWait (the fast clock's lock step, common/tick_scope.h), which counts in
 * ttbot_test_tick_lock_step_waits instead. Written in C: glibc declares these functions noexcept
 * for C++. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <linux/futex.h>
#include <poll.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

int ttbot_rt_in_tick(void);
int ttbot_rt_in_lock_step_wait(void);
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);
void* __libc_memalign(size_t, size_t);

atomic_long ttbot_test_tick_allocations;
atomic_long ttbot_test_tick_blocking_calls;
atomic_long ttbot_test_tick_syscalls;
atomic_long ttbot_test_tick_lock_step_waits;
atomic_int ttbot_test_armed;

static void count_allocation(void) {
  if (atomic_load_explicit(&ttbot_test_armed, memory_order_relaxed) && ttbot_rt_in_tick())
    atomic_fetch_add(&ttbot_test_tick_allocations, 1);
}
static void count_blocking(void) {
  if (atomic_load_explicit(&ttbot_test_armed, memory_order_relaxed) && ttbot_rt_in_tick())
    atomic_fetch_add(&ttbot_test_tick_blocking_calls, 1);
}

void* malloc(size_t n) { count_allocation(); return __libc_malloc(n); }
void* calloc(size_t a, size_t b) { count_allocation(); return __libc_calloc(a, b); }
void* realloc(void* p, size_t n) { count_allocation(); return __libc_realloc(p, n); }
void free(void* p) { if (p) count_allocation(); __libc_free(p); }
void* aligned_alloc(size_t al, size_t n) { count_allocation(); return __libc_memalign(al, n); }
void* memalign(size_t al, size_t n) { count_allocation(); return __libc_memalign(al, n); }
int posix_memalign(void** out, size_t al, size_t n) {
  count_allocation();
  *out = __libc_memalign(al, n);
  return *out ? 0 : 12;
}

#define INTERPOSE(ret, name, params, args)                  \
  ret name params {                                         \
    static ret(*real) params = NULL;                        \
    count_blocking();                                       \
    if (!real) real = (ret(*) params)dlsym(RTLD_NEXT, #name); \
    return real args;                                       \
  }
INTERPOSE(int, pthread_mutex_lock, (pthread_mutex_t * m), (m))
INTERPOSE(int, pthread_cond_wait, (pthread_cond_t * c, pthread_mutex_t* m), (c, m))
INTERPOSE(int, pthread_cond_timedwait, (pthread_cond_t * c, pthread_mutex_t* m, const struct timespec* t), (c, m, t))
INTERPOSE(int, nanosleep, (const struct timespec* a, struct timespec* b), (a, b))
INTERPOSE(int, clock_nanosleep, (clockid_t c, int f, const struct timespec* a, struct timespec* b), (c, f, a, b))
INTERPOSE(int, usleep, (useconds_t u), (u))
INTERPOSE(ssize_t, write, (int fd, const void* b, size_t n), (fd, b, n))
INTERPOSE(ssize_t, read, (int fd, void* b, size_t n), (fd, b, n))
INTERPOSE(ssize_t, send, (int fd, const void* b, size_t n, int f), (fd, b, n, f))
INTERPOSE(ssize_t, sendto, (int fd, const void* b, size_t n, int f, const struct sockaddr* a, socklen_t l), (fd, b, n, f, a, l))
INTERPOSE(ssize_t, sendmsg, (int fd, const struct msghdr* m, int f), (fd, m, f))
INTERPOSE(ssize_t, recvfrom, (int fd, void* b, size_t n, int f, struct sockaddr* a, socklen_t* l), (fd, b, n, f, a, l))
INTERPOSE(int, poll, (struct pollfd * p, nfds_t n, int t), (p, n, t))
INTERPOSE(int, select, (int n, fd_set* r, fd_set* w, fd_set* e, struct timeval* t), (n, r, w, e, t))
INTERPOSE(int, fsync, (int fd), (fd))
#undef INTERPOSE

/* System calls that can put the caller to sleep. For SYS_futex, `arg1` is the operation. */
static int blocking_syscall(long number, long arg1) {
  switch (number) {
    case SYS_futex: {
      const int cmd = (int)arg1 & FUTEX_CMD_MASK;
      return cmd == FUTEX_WAIT || cmd == FUTEX_WAIT_BITSET || cmd == FUTEX_LOCK_PI ||
             cmd == FUTEX_WAIT_REQUEUE_PI
#ifdef FUTEX_LOCK_PI2
             || cmd == FUTEX_LOCK_PI2
#endif
          ;  /* FUTEX_WAKE, _REQUEUE, _TRYLOCK_PI, _UNLOCK_PI never sleep */
    }
#ifdef SYS_futex_waitv
    case SYS_futex_waitv:
#endif
    case SYS_nanosleep: case SYS_clock_nanosleep: case SYS_pause: case SYS_rt_sigsuspend:
    case SYS_rt_sigtimedwait: case SYS_wait4: case SYS_waitid:
    case SYS_read: case SYS_readv: case SYS_pread64: case SYS_preadv:
    case SYS_write: case SYS_writev: case SYS_pwrite64: case SYS_pwritev:
    case SYS_recvfrom: case SYS_recvmsg: case SYS_recvmmsg:
    case SYS_sendto: case SYS_sendmsg: case SYS_sendmmsg:
    case SYS_accept: case SYS_accept4: case SYS_connect:
    case SYS_poll: case SYS_ppoll: case SYS_select: case SYS_pselect6:
    case SYS_epoll_wait: case SYS_epoll_pwait: case SYS_io_getevents:
    case SYS_fsync: case SYS_fdatasync: case SYS_msync: case SYS_flock:
      return 1;
    default:
      return 0;
  }
}

typedef long (*syscall_fn)(long, ...);
static syscall_fn real_syscall;
/* Resolved before main, so that a first syscall() inside a tick does not run dlsym there. */
__attribute__((constructor)) static void resolve_syscall(void) {
  real_syscall = (syscall_fn)dlsym(RTLD_NEXT, "syscall");
}

/* The kernel takes at most six arguments; like glibc's own syscall(), read six (those the
 * caller did not pass are ignored by the call). */
long syscall(long number, ...) {
  va_list ap;
  long a[6];
  va_start(ap, number);
  for (int i = 0; i < 6; ++i) a[i] = va_arg(ap, long);
  va_end(ap);
  if (atomic_load_explicit(&ttbot_test_armed, memory_order_relaxed) && ttbot_rt_in_tick()) {
    atomic_fetch_add(&ttbot_test_tick_syscalls, 1);
    if (blocking_syscall(number, a[1])) {
      if (number == SYS_futex && ttbot_rt_in_lock_step_wait())
        atomic_fetch_add(&ttbot_test_tick_lock_step_waits, 1);
      else
        atomic_fetch_add(&ttbot_test_tick_blocking_calls, 1);
    }
  }
  if (!real_syscall) resolve_syscall();
  return real_syscall(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}
