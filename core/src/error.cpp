#include <meniscus/error.hpp>

#include <algorithm>
#include <numeric>

namespace meniscus {

namespace {

// Control characters (a key "a\u0000b" from a JSON file) would cut or garble the one-line message
// on a terminal: they are written as JSON escapes instead.
std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\u00";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

std::string InputError::format(const std::string& file, const std::string& pointer, const std::string& expected,
                               const std::string& found, const std::vector<std::string>& suggestions) {
  std::string s = file.empty() ? std::string("<input>") : file;
  s += ": at ";
  s += pointer.empty() ? std::string("/") : pointer;
  s += ": expected " + expected + ", found " + found;
  if (!suggestions.empty()) {
    s += " (did you mean ";
    for (std::size_t i = 0; i < suggestions.size(); ++i) {
      if (i) s += i + 1 == suggestions.size() ? " or " : ", ";
      s += "'" + suggestions[i] + "'";
    }
    s += "?)";
  }
  return printable(s);
}

InputError::InputError(std::string file_, std::string pointer_, std::string expected_, std::string found_,
                       std::vector<std::string> suggestions_)
    : std::runtime_error(format(file_, pointer_, expected_, found_, suggestions_)),
      file(std::move(file_)),
      pointer(std::move(pointer_)),
      expected(std::move(expected_)),
      found(std::move(found_)),
      suggestions(std::move(suggestions_)) {}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  std::iota(prev.begin(), prev.end(), 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::vector<std::string> nearest_names(const std::string& name, const std::vector<std::string>& candidates,
                                       std::size_t max_n) {
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const auto& c : candidates) {
    std::size_t d = edit_distance(name, c);
    // A candidate containing the name (or vice versa) is a good suggestion even if far in edits.
    if (c.find(name) != std::string::npos || name.find(c) != std::string::npos) d = std::min<std::size_t>(d, 2);
    // So is one that begins like it ('quintc' for quintic_spline): the distance to the candidate's prefix, plus one.
    for (std::size_t len = name.size() > 1 ? name.size() - 1 : 1; len <= name.size() + 1 && len < c.size(); ++len)
      d = std::min(d, 1 + edit_distance(name, c.substr(0, len)));
    scored.emplace_back(d, c);
  }
  std::stable_sort(scored.begin(), scored.end(), [](auto& x, auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  const std::size_t limit = std::max<std::size_t>(3, name.size() / 2);
  for (auto& [d, c] : scored) {
    if (out.size() >= max_n) break;
    // a name may come from several places (schemes/ of two data directories): suggest it once
    if (d <= limit && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

}  // namespace meniscus
