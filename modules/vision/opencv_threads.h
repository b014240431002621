// OpenCV's parallel_for hands work to a pool of worker threads that the first caller creates:
// called from a loop, they would inherit the loop's name ("mca:loop:vision", several times),
// its SCHED_FIFO priority and nothing of its CPU plan, and compete with the loops for the CPUs.
// The modules here do their image work within their loop's period, on the loop's thread, so
// OpenCV runs on the calling thread: every module that calls OpenCV in a loop calls this in
// configure() (before any loop starts), and a part has no threads that are not its own.
#pragma once

namespace mca::vision {

// cv::setNumThreads(0) once per process: OpenCV's functions run on the thread that calls them.
void run_opencv_on_calling_thread();

}  // namespace mca::vision
