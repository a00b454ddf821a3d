#include "rt/tick_lock.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include "rt/clock.h"

namespace ttbot::rt {

TickLock::TickLock(int64_t spin_ns) : spin_ns_(spin_ns) {
  pthread_mutexattr_t attr;
  pthread_mutexattr_init(&attr);
  const int e = pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT);
  const int f = e ? e : pthread_mutex_init(&mutex_, &attr);
  pthread_mutexattr_destroy(&attr);
  if (f) throw std::runtime_error(std::string("TickLock: a priority-inheritance mutex: ") + std::strerror(f));
}

TickLock::~TickLock() { pthread_mutex_destroy(&mutex_); }

int64_t TickLock::Lock() {
  if (pthread_mutex_trylock(&mutex_) == 0) return 0;
  const int64_t t0 = MonotonicNowNs();
  for (;;) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();  // a spin-wait hint to the core
#endif
    if (pthread_mutex_trylock(&mutex_) == 0) return MonotonicNowNs() - t0;
    if (MonotonicNowNs() - t0 > spin_ns_) break;
  }
  const int e = pthread_mutex_lock(&mutex_);
  if (e) throw std::runtime_error(std::string("TickLock: ") + std::strerror(e));
  return MonotonicNowNs() - t0;
}

void TickLock::Unlock() { pthread_mutex_unlock(&mutex_); }

}  // namespace ttbot::rt
