// Text files others read (CSV tables, JSON): one CSV field rule and one way to write a file, so that
// every table pipeflow writes quotes the same way and no reader ever sees half a file.
#pragma once
#include <string>

namespace pipeflow {

/// One CSV field (RFC 4180): quoted, with its quotes doubled, when it holds a comma, a quote or a
/// line break; as it is otherwise.
std::string csv_cell(const std::string& s);

/// Writes `text` to `path` through a temporary file beside it, checked (write, flush, close) and
/// renamed over `path` only when complete: a failure (no such folder, a full disk, no permission)
/// leaves any earlier file untouched and no partial one, and throws std::runtime_error naming the
/// path and the reason.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace pipeflow
