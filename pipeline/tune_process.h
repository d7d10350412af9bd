#pragma once
// Process-wide settings that make texflat's solvers fast, in one explicit call. The texflat
// command calls it once at start; the library never does (an application decides how its
// process allocates and threads). A library user may call it, ideally before any other
// texflat function; it is idempotent. What it changes:
//
// - glibc malloc keeps freed memory in the heap (mmap threshold 32 MB, trim threshold 512 MB):
//   the solvers allocate and free arrays of tens of MB per Newton / Levenberg-Marquardt step,
//   which glibc would otherwise map afresh and unmap each time, paying the page faults again
//   (costly on virtual machines). Peak memory is unchanged.
// - SuiteSparse (CHOLMOD, also inside Ceres) allocates through malloc wrappers that advise
//   transparent huge pages on arrays of 8 MB and more, for the same page faults. Same memory,
//   same semantics as malloc.
// - OpenBLAS runs on one thread (unless OPENBLAS_NUM_THREADS is set), and OpenMP gets no
//   active parallel level (unless OMP_NUM_THREADS, OMP_THREAD_LIMIT or OMP_MAX_ACTIVE_LEVELS
//   is set), so CHOLMOD's fixed 4-thread regions run serially: a mesh's supernodes are small
//   but for the last few separators, and idle BLAS threads and OpenMP wake-ups cost more than
//   they gain. This serializes every OpenMP region of the process. A program that links
//   tune_process also takes libgomp's GOMP_parallel (GCC's `#pragma omp parallel`): once
//   serialized, each such region runs on the thread that opens it, TBB's workers included,
//   without libgomp's team of one and its futex calls (tune_process.cpp). No effect with
//   another BLAS or OpenMP runtime.
namespace pipeline {

void tune_process();

}  // namespace pipeline
