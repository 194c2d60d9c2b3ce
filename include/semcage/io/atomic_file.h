#pragma once
// Writing a file so that the user's previous version survives any failure -- a crash, Ctrl+C, a
// full disk or a writer that throws halfway: the new content goes to a temporary file beside the
// target, is flushed to the disk, and only then renamed over the target, which POSIX file systems
// do in one step. Every writer of semcage's files (meshes, annotations, weights, sessions) goes
// through it.

#include <functional>
#include <iosfwd>
#include <string>

namespace semcage::io {

/// Writes the file at `path` with what `write` puts into the stream it is given.
///
/// - path: the file to create or replace. A symbolic link is followed (the link stays, its target
///   is replaced); an existing target that is not a regular file (/dev/null, a FIFO) is written
///   in place, since it cannot be replaced.
/// - write: fills the stream; it may throw.
///
/// A replaced file keeps its permissions; a new one gets 0666 less the umask, as any new file.
/// Throws std::runtime_error naming `path` and the reason ("No space left on device") when the
/// temporary file cannot be made, written, flushed or renamed; whatever `write` throws passes
/// through. In every failure the file at `path` is as it was and no temporary file is left.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace semcage::io
