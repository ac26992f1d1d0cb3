#include "sphlab/diagnostics.hpp"

#include <algorithm>
#include <numeric>

namespace sphlab {

std::string InputIssue::str() const {
  std::string s = "error at " + (pointer.empty() ? std::string("/") : pointer) + ": " + message;
  if (!fix.empty()) s += " (fix: " + fix + ")";
  return s;
}

void IssueList::add(std::string pointer, std::string message, std::string fix) {
  issues_.push_back({std::move(pointer), std::move(message), std::move(fix)});
}

void IssueList::throw_if_any() const {
  if (!issues_.empty()) throw InputError(issues_);
}

static std::string format_issues(const std::vector<InputIssue>& issues) {
  std::string s;
  for (const auto& issue : issues) s += (s.empty() ? "" : "\n") + issue.str();
  return s;
}

InputError::InputError(std::vector<InputIssue> issues)
    : std::runtime_error(format_issues(issues)), issues_(std::move(issues)) {}

InputError::InputError(std::string pointer, std::string message, std::string fix)
    : InputError(std::vector<InputIssue>{{std::move(pointer), std::move(message), std::move(fix)}}) {}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best.empty() ? std::string{} : "; did you mean '" + best + "'?";
}

std::string join(const std::vector<std::string>& words, const std::string& sep) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : sep) + w;
  return s;
}

}  // namespace sphlab
