#pragma once
// Writing output files so that a reader never sees half of one, and the rule of what an input path
// may name (a regular file; not a folder, a named FIFO or a device). Every writer of the project goes through WriteFileAtomically.
#include <iosfwd>
#include <string>

namespace skytrack {

// Writes `content` to `path` as a whole or not at all: the bytes go to a temporary file in the
// same folder (".NAME.tmp-PID"), which is flushed, closed, checked and then renamed over `path`
// (rename is atomic on POSIX file systems, so a reader sees the old file or the new one, never
// a cut one; a killed writer leaves at most a hidden temporary file). When `path` exists and is
// not a regular file (a character device such as /dev/full or /dev/stdout, a FIFO) it is written
// in place, with the same checks. Any failure removes the temporary file and throws InputError
// naming `path` and the reason (exit 2): "cannot write: No space left on device", "is a directory".
void WriteFileAtomically(const std::string& path, const std::string& content);

// Flushes `out` and throws InputError naming `name` when the stream is in a failed state
// (e.g. standard output redirected to a full disk).
void CheckStreamWritten(std::ostream& out, const std::string& name);

// The one rule of what an input path may name (docs/outputs.md "What the readers check"), for
// every reader of the project; it looks at the file's type only (stat, never open), so it cannot
// block:
//   - a regular file: read;
//   - a pipe that is already open in this process, reached as /dev/fd/N, /proc/self/fd/N or
//     /dev/stdin (what `<(...)` and `... | skytrack CMD /dev/stdin` give; its writer exists or has
//     finished, so reading it ends): read;
//   - a folder: InputError "cannot read: is a directory (expected a file)";
//   - a named FIFO (mkfifo; opening it waits for a writer that may never come), a socket, a
//     character or block device (/dev/zero never ends, a terminal waits for typing): InputError
//     "cannot read: is a FIFO (named pipe), not a regular file (a pipe is read only when given as
//     <(...) or /dev/stdin)", "... is a character device, not a regular file", ...
// A path that does not exist returns normally (the caller names what is missing).
void CheckInputFileType(const std::string& path);

// CheckInputFileType, then InputError "cannot open file for reading" when `path` does not exist
// or cannot be opened; returns normally for a readable file.
void CheckReadableFile(const std::string& path);

// Removes `path` when it exists (a file); throws InputError naming it when that fails.
void RemoveFileIfPresent(const std::string& path);

}  // namespace skytrack
