#pragma once
// Writing output files so that a reader never sees half of one, and reading inputs whose path
// might name a folder. Every writer of the project goes through WriteFileAtomically.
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

// Throws InputError "is a directory" when `path` names a folder and "cannot open file for
// reading" when it does not exist or cannot be read; returns normally for a readable file.
void CheckReadableFile(const std::string& path);

// Removes `path` when it exists (a file); throws InputError naming it when that fails.
void RemoveFileIfPresent(const std::string& path);

}  // namespace skytrack
