// Checks on report.html shared by the report tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

namespace swan::testing {

// Succeeds when every non-void element of `html` is closed in order (a well-formedness check
// that ignores attributes' content, comments and the doctype).
inline ::testing::AssertionResult TagsBalance(const std::string& html) {
  static const std::vector<std::string> kVoid = {"meta", "img", "br", "hr", "link", "input"};
  std::vector<std::string> stack;
  std::size_t i = 0;
  while ((i = html.find('<', i)) != std::string::npos) {
    const std::size_t end = html.find('>', i);
    if (end == std::string::npos) return ::testing::AssertionFailure() << "unterminated tag";
    const std::string tag = html.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty() || tag[0] == '!') continue;
    const bool closing = tag[0] == '/';
    std::string name;
    for (std::size_t k = closing ? 1 : 0; k < tag.size() && (std::isalnum(tag[k]) != 0); ++k) {
      name += static_cast<char>(std::tolower(tag[k]));
    }
    if (name.empty()) return ::testing::AssertionFailure() << "a tag without a name: <" << tag;
    if (closing) {
      if (stack.empty() || stack.back() != name) {
        return ::testing::AssertionFailure()
               << "</" << name << "> closes <" << (stack.empty() ? "nothing" : stack.back()) << ">";
      }
      stack.pop_back();
    } else if (tag.back() != '/' && std::find(kVoid.begin(), kVoid.end(), name) == kVoid.end()) {
      stack.push_back(name);
    }
  }
  if (!stack.empty())
    return ::testing::AssertionFailure() << "<" << stack.back() << "> is never closed";
  return ::testing::AssertionSuccess();
}

// Succeeds when `html` loads nothing from elsewhere and runs nothing.
inline ::testing::AssertionResult SelfContained(const std::string& html) {
  for (const char* bad : {"http:", "https:", "<script", "javascript:", "<link", "@import"}) {
    if (html.find(bad) != std::string::npos) {
      return ::testing::AssertionFailure() << "report.html contains '" << bad << "'";
    }
  }
  std::size_t i = 0;
  while ((i = html.find("src=\"", i)) != std::string::npos) {
    i += 5;
    if (html.compare(i, 5, "data:") != 0) {
      return ::testing::AssertionFailure() << "a src that is not a data URI at " << i;
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace swan::testing
