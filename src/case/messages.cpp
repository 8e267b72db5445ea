#include "messages.hpp"

#include <algorithm>
#include <charconv>
#include <map>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"

namespace ancfit::case_detail {
namespace {

// Optimal string alignment distance: Levenshtein plus adjacent transpositions,
// so that "lenght" is one edit from "length".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

}  // namespace

std::string in_quotes(std::string_view text) {
  constexpr std::size_t kMaxShown = 60;
  std::string shown(text.substr(0, kMaxShown));
  if (text.size() > kMaxShown) shown += "...";
  return "\"" + shown + "\"";
}

std::string describe(const toml::node& node) {
  if (const auto* s = node.as_string()) return "the string " + in_quotes(s->get());
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return format_number(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = node.as_array())
    return a->empty() ? "an empty array"
                      : "an array of " + std::to_string(a->size()) + (a->size() == 1 ? " element" : " elements");
  if (node.is_table()) return "a table";
  return "a date or time";
}

std::string suggestion(std::string_view wrong, const std::vector<std::string>& candidates) {
  const std::string* best = nullptr;
  std::size_t best_distance = 3;
  for (const auto& candidate : candidates) {
    const std::size_t distance = edit_distance(wrong, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = &candidate;
    }
  }
  return best ? " (did you mean " + *best + "?)" : "";
}

std::vector<std::string> split_dotted(std::string_view dotted) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    parts.emplace_back(dotted.substr(start, dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return parts;
}

std::optional<std::size_t> parse_index(std::string_view text) {
  std::size_t index = 0;
  if (text.empty() || text.size() > 9) return std::nullopt;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (error != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return index;
}

std::string join(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : std::string(prefix) + "." + std::string(key);
}

const toml::node* find_node(const toml::table& root, std::string_view dotted) {
  const toml::node* node = &root;
  for (const auto& part : split_dotted(dotted)) {
    if (const auto* table = node->as_table()) {
      node = table->get(part);
    } else if (const auto* array = node->as_array()) {
      const auto index = parse_index(part);
      node = index && *index < array->size() ? array->get(*index) : nullptr;
    } else {
      node = nullptr;
    }
    if (!node) return nullptr;
  }
  return node;
}

std::string Origins::of(const std::string& key) const {
  for (std::string prefix = key;;) {
    if (overridden_.count(prefix)) return file_ + ": --set " + key;
    const auto dot = prefix.rfind('.');
    if (dot == std::string::npos) break;
    prefix.resize(dot);
  }
  const toml::node* node = root_ ? find_node(*root_, key) : nullptr;
  return of(key, node);
}

std::string Origins::of(const std::string& key, const toml::node* node) const {
  if (overridden_.count(key)) return file_ + ": --set " + key;
  if (node && node->source().begin.line > 0)
    return file_ + ":" + std::to_string(node->source().begin.line) + ": " + key;
  return file_ + ": " + key;
}

void fail(const std::string& origin, std::string_view expected, std::string_view got) {
  throw InputError(origin + ": expected " + std::string(expected) + ", got " + std::string(got));
}

void Checker::require(bool ok, const std::string& key, std::string_view expected, std::string_view got) const {
  if (!ok) fail(origin_of_(key), expected, got);
}

void Checker::bound(const KeyBound& bound, double v, bool integer, const std::string& key) const {
  if (bound.admits(v)) return;
  require(false, key, bound.expected(), integer ? std::to_string(static_cast<long long>(v)) : format_number(v));
}

const std::vector<std::string>& keys_of_table(std::string_view table) {
  static const std::map<std::string, std::vector<std::string>, std::less<>> tables = [] {
    std::map<std::string, std::vector<std::string>, std::less<>> t;
    for (const CaseKey& key : case_schema())
      if (!key.table.empty()) t[key.table].push_back(key.name);
    return t;
  }();
  static const std::vector<std::string> none;
  const auto it = tables.find(table);
  return it == tables.end() ? none : it->second;
}

const std::vector<std::string>& top_level_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const CaseKey& key : case_schema()) {
      const std::string& name = key.table.empty() ? key.name : key.table;
      if (!contains(k, name)) k.push_back(name);
    }
    return k;
  }();
  return keys;
}

bool contains(const std::vector<std::string>& keys, std::string_view key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

}  // namespace ancfit::case_detail
