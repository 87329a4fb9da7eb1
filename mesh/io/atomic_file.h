// Atomic output: write to a temporary file in the target's folder, then rename over the target.
#pragma once
#include <functional>
#include <ostream>
#include <string>

namespace hexflow {

// Calls `write` with a stream on a temporary file beside `path`; on success renames it to
// `path`. If `write` throws or the stream fails, the temporary is removed and `path` is left
// untouched; throws IoError (or rethrows).
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                      bool binary = false);

// For writers that need a file name (OpenMesh): `write` gets the temporary path.
void write_atomically_to_path(const std::string& path,
                              const std::function<void(const std::string& tmp_path)>& write);

}  // namespace hexflow
