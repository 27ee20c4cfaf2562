// SPDX-License-Identifier: BSD-3-Clause
// The calling thread's CPU clock, in core so that the planner, the benchmarks and the solver's
// budget tests read one definition.
#pragma once

namespace flinq {

/// Seconds of CPU time the calling thread has used, from an arbitrary origin (POSIX
/// CLOCK_THREAD_CPUTIME_ID). Unlike the wall clock it does not advance while the thread is
/// descheduled, so other processes' load does not stretch what it measures. Never goes back
/// and does not allocate: usable as an IlqSolver clock in an allocation-free loop.
double ThreadCpuSeconds();

}  // namespace flinq
