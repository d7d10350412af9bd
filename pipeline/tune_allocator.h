#pragma once
// Process-wide malloc settings for the texflat program and its benchmarks (never called by
// the library stages themselves: an application decides how its process allocates).
//
// The solvers allocate and free arrays of tens of MB per Newton / Levenberg-Marquardt step.
// glibc serves such sizes with fresh mmap()s and returns them at free(), so every step
// pays its page faults again; on virtual machines a fault is costly (a third of the
// refinement's time here, as system time). Raising the mmap and trim thresholds keeps
// freed memory in the heap for the next step. Peak memory is unchanged.
namespace pipeline {

void tune_allocator();

}  // namespace pipeline
