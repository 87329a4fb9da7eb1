// libFuzzer harness of one mesh reader: the input bytes are read as a file of the format given at
// compile time (HEXFLOW_FUZZ_FORMAT, HEXFLOW_FUZZ_FILE). Formats read by a library that opens a
// path itself (HEXFLOW_FUZZ_NEEDS_FILE: Exodus II) get the bytes in a temporary file of that
// name, written before every run. With HEXFLOW_FUZZ_SKIP_HDF5 (Exodus II) inputs with the HDF5
// signature are skipped: netCDF-4 files are parsed by Debian's HDF5 1.10.8, which libFuzzer makes
// free an invalid pointer (H5G__link_release_table from nc_open) within seconds of mutating one
// valid file; that is HDF5's bug, out of our reach, and would end every run at once. The classic
// netCDF path (our header check, netCDF-C, the Exodus library, our reader) is fuzzed. A typed
// hexflow::Error is the expected
// outcome of bad input; anything else (a crash, a sanitizer report, another exception, an
// allocation beyond -rss_limit_mb or -malloc_limit_mb) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#ifdef HEXFLOW_FUZZ_NEEDS_FILE
#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#endif

#include "mesh/errors.h"
#include "mesh/io/io_detail.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::string file = HEXFLOW_FUZZ_FILE;
#ifdef HEXFLOW_FUZZ_SKIP_HDF5
  if (bytes.substr(0, 4) == "\x89HDF") return -1;  // -1: not added to the corpus
#endif
#ifdef HEXFLOW_FUZZ_NEEDS_FILE
  // One file per process (libFuzzer's -jobs / -fork run several), in /dev/shm when it exists,
  // removed when the process exits normally.
  static std::string tmp;
  if (tmp.empty()) {
    const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    tmp = std::string(dir) + "/hexflow_fuzz_" + std::to_string(getpid()) + "_" + HEXFLOW_FUZZ_FILE;
    std::atexit([] { std::remove(tmp.c_str()); });
  }
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) __builtin_trap();
    if (size && std::fwrite(data, 1, size, f) != size) __builtin_trap();
    std::fclose(f);
  }
  file = tmp;
#endif
  try {
    hexflow::io::RawMesh m = hexflow::io::read_raw(HEXFLOW_FUZZ_FORMAT, file, bytes);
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
