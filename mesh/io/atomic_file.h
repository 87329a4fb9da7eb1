// Atomic output: write to a temporary file in the target's folder, then rename over the target.
#pragma once
#include <chrono>
#include <cstddef>
#include <functional>
#include <ostream>
#include <string>

namespace hexflow {

// Calls `write` with a stream on a temporary file beside `path`; on success renames it to
// `path`. If `write` throws or the stream fails, the temporary is removed and `path` is left
// untouched; throws IoError (or rethrows). The temporary of "DIR/NAME.EXT" is
// "DIR/.NAME.EXT.tmp<pid>_<8 hex digits>.EXT"; before writing, stale temporaries of the same
// target are removed (remove_stale_temporaries).
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                      bool binary = false);

// For writers that need a file name (OpenMesh): `write` gets the temporary path.
void write_atomically_to_path(const std::string& path,
                              const std::function<void(const std::string& tmp_path)>& write);

// What a file name says about being a temporary of the target file name `target_filename`.
struct TempFileInfo {
  bool matches = false;  // exactly our pattern for this target
  long pid = 0;          // the writing process; 0 when the name holds none (8 decimal digits)
};
TempFileInfo parse_temp_name(const std::string& target_filename, const std::string& name);

// Removes the temporaries of `path` (our exact naming pattern, regular files only) that a killed
// or crashed writer left: those whose process no longer exists, and those not modified for
// `max_age` (a reused process id, or a name without one). A live writer's temporary in another
// process is kept: its process exists and it is being written. Returns how many were removed.
std::size_t remove_stale_temporaries(const std::string& path,
                                     std::chrono::seconds max_age = std::chrono::minutes(10));

}  // namespace hexflow
