#pragma once
// ttbot-bench stages of message authentication (wire/message_auth.h): verifying a signed message
// on a listener thread, beside decoding the same message, for a TT_CONTROL command and for a
// racket tracker model push (the shipped model, ~8 kB).

#include "app/bench_measure.h"

namespace ttbot::bench {

Result BenchDecodeControl(double seconds);
Result BenchVerifyControl(double seconds);
Result BenchDecodeRacketModel(double seconds);
Result BenchVerifyRacketModel(double seconds);

}  // namespace ttbot::bench
