// Line-by-line reading of text files held in memory (CSV tracks, LED schedules).
#pragma once

#include <string_view>

#include "core/common/error.h"

namespace swan {

// Calls `line(number, text)` for every line of `text`, numbered from 1, without its "\n" or
// "\r\n" ending (the last line may have none). `line` returns Expected<void>; the first error
// stops the reading and is returned.
template <typename LineFn>
Expected<void> ForEachLine(std::string_view text, LineFn&& line) {
  std::size_t pos = 0;
  int number = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view current = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    if (!current.empty() && current.back() == '\r') current.remove_suffix(1);
    if (auto ok = line(number, current); !ok) return ok;
  }
  return {};
}

}  // namespace swan
