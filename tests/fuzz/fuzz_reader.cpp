// libFuzzer harness of one mesh reader: the input bytes are read as a file of the format given at
// compile time (HEXFLOW_FUZZ_FORMAT, HEXFLOW_FUZZ_FILE). A typed hexflow::Error is the expected
// outcome of bad input; anything else (a crash, a sanitizer report, another exception, an
// allocation beyond -rss_limit_mb or -malloc_limit_mb) is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mesh/errors.h"
#include "mesh/io/io_detail.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    hexflow::io::RawMesh m = hexflow::io::read_raw(HEXFLOW_FUZZ_FORMAT, HEXFLOW_FUZZ_FILE, bytes);
    // What a reader returns must be usable: every cell's vertices are valid point indices.
    const auto np = static_cast<long long>(m.points.size());
    for (const auto& h : m.hexes)
      for (int v : h)
        if (v < 0 || v >= np) __builtin_trap();
    for (const auto& q : m.quads)
      for (int v : q)
        if (v < 0 || v >= np) __builtin_trap();
    for (const auto& [name, values] : m.point_fields)
      if (values.size() != m.points.size()) __builtin_trap();
  } catch (const hexflow::Error&) {
  }
  return 0;
}
