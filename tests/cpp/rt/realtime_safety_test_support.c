/* Interposes the C allocator and the usual blocking calls in the realtime-safety test and
 * counts the calls made inside a tick (ttbot_rt_in_tick()). Symbols defined in the executable
 * take precedence over libc's for every library of the process (MuJoCo, LCM, and libstdc++'s
 * operator new, which calls malloc), so nothing inside a tick escapes the count.
 * Written in C: glibc declares these functions noexcept for C++. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

int ttbot_rt_in_tick(void);
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);
void* __libc_memalign(size_t, size_t);

atomic_long ttbot_test_tick_allocations;
atomic_long ttbot_test_tick_blocking_calls;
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
