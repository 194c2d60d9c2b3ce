#include "core/memory.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace semcage {

std::optional<std::size_t> available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::size_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * std::size_t{1024};
  return std::nullopt;
}

std::string format_bytes(double bytes) {
  char buf[64];
  if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", bytes / 1e9);
  else if (bytes >= 1e6) std::snprintf(buf, sizeof buf, "%.0f MB", bytes / 1e6);
  else if (bytes >= 1e3) std::snprintf(buf, sizeof buf, "%.0f KB", bytes / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  return buf;
}

void require_memory(double bytes, const std::string& what, const std::string& file,
                    std::optional<std::size_t> available) {
  if (!available) available = available_memory();
  if (!available || bytes <= 0.9 * static_cast<double>(*available)) return;
  throw InputError(file, what + " need " + format_bytes(bytes) + ", but only " +
                             format_bytes(static_cast<double>(*available)) +
                             " of memory is available without swapping; use a coarser mesh or cage, or free memory");
}

}  // namespace semcage
