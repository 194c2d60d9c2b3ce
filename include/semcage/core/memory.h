#pragma once
// Memory the machine can give without swapping, and a check before large allocations (issue 8:
// refuse what does not fit, with a message that says how much it needs, never swap).

#include <cstddef>
#include <optional>
#include <string>

namespace semcage {

/// Bytes the kernel says can be allocated without swapping (Linux: MemAvailable in
/// /proc/meminfo); nullopt where that is unknown.
std::optional<std::size_t> available_memory();

/// "8.0 GB", "512 MB", "12 KB", "100 bytes".
std::string format_bytes(double bytes);

/// Throws InputError(file, ...) when `bytes` (for `what`, e.g. "dense weights, 1000000 x 1000
/// doubles") exceed 90 % of the available memory; does nothing when that is unknown.
/// `available` overrides the measurement (for tests).
void require_memory(double bytes, const std::string& what, const std::string& file,
                    std::optional<std::size_t> available = std::nullopt);

/// Asks for transparent huge pages on the whole 2 MiB pages inside [data, data + bytes), for a
/// large buffer about to be written for the first time. Fresh memory is faulted in 4 KiB at a
/// time; on the virtual machines semcage is benchmarked on that costs about 4 ms per MiB, more
/// than computing or copying what goes into it. Huge pages, where the system grants them on
/// request (/sys/kernel/mm/transparent_hugepage/enabled = madvise), cut it many times. Only
/// advice: under 8 MiB, without them, or elsewhere than Linux, nothing happens.
void advise_huge_pages(void* data, std::size_t bytes);

/// Bytes of a dense #V x #C matrix of doubles (as a double: no overflow for hostile sizes).
inline double dense_weight_bytes(double rows, double cols) { return rows * cols * 8.0; }

}  // namespace semcage
