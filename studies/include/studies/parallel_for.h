#pragma once
// The one thread pool of the program: indices handed out in ascending order.
#include <cstddef>
#include <functional>

namespace rvbench::studies {

/// Calls body(i) once for every i in [0, count) on min(jobs, count) threads
/// (at least one), each thread taking the next index not yet taken. Which
/// thread runs an index varies from run to run: a body whose results must
/// not depend on the thread count writes them by index. When a body throws,
/// no further index is started, and the first exception is rethrown once
/// every thread has stopped.
void parallel_for(std::size_t count, int jobs, const std::function<void(std::size_t)>& body);

}  // namespace rvbench::studies
