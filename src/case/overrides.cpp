// `--set KEY=VALUE`: applied to the parsed TOML tree before it is read, so
// that the reader and the validator see an override like any other value.
#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "messages.hpp"

namespace ancfit::case_detail {

std::optional<std::string> canonical_case_key(std::string_view dotted) {
  const auto parts = split_dotted(dotted);
  if (parts.size() == 1 && parts[0] == "name") return parts[0];
  if (parts.size() == 2 && parts[0] != "load" && contains(keys_of_table(parts[0]), parts[1]))
    return parts[0] + "." + parts[1];
  if (parts.size() == 3 && parts[0] == "load" && contains(keys_of_table("load"), parts[2])) {
    if (const auto index = parse_index(parts[1])) return "load." + std::to_string(*index) + "." + parts[2];
  }
  return std::nullopt;
}

std::string apply_override(toml::table& root, const std::string& assignment, const std::string& file) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0)
    throw InputError(file + ": --set " + assignment + ": expected KEY=VALUE, got " + in_quotes(assignment));
  std::string key = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  key.erase(key.find_last_not_of(" \t") + 1);
  key.erase(0, key.find_first_not_of(" \t"));

  const auto canonical = canonical_case_key(key);
  if (!canonical) {
    std::vector<std::string> candidates = case_keys();
    const auto parts = split_dotted(key);
    if (parts.size() == 3 && parts[0] == "load")
      for (const auto& name : keys_of_table("load")) candidates.push_back("load." + parts[1] + "." + name);
    throw InputError(file + ": --set " + key + ": unknown key" + suggestion(key, candidates));
  }

  // A bare word (or anything that is not one TOML value) is a string.
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
  }
  if (parsed.size() != 1 || !parsed.contains("v")) {
    parsed = toml::table{};
    parsed.insert("v", text);
  }
  const toml::node& value = *parsed.get("v");

  const auto parts = split_dotted(*canonical);
  const auto origin_of_node = [&](const std::string& name, const toml::node* node) {
    return Origins(file, &root, {}).of(name, node);
  };
  if (parts.size() == 1) {
    root.insert_or_assign(parts[0], value);
    return *canonical;
  }
  toml::table* target = nullptr;
  if (parts[0] == "load") {
    if (!root.contains("load")) root.insert("load", toml::array{});
    auto* loads = root.get("load")->as_array();
    if (!loads)
      fail(origin_of_node("load", root.get("load")), "an array of tables ([[load]])", describe(*root.get("load")));
    const std::size_t index = *parse_index(parts[1]);
    if (index > loads->size())
      throw InputError(file + ": --set " + *canonical + ": expected a load index <= " + std::to_string(loads->size()) +
                       " (the case has " + std::to_string(loads->size()) + " [[load]] tables), got " + parts[1]);
    if (index == loads->size()) loads->push_back(toml::table{});
    target = loads->get(index)->as_table();
    if (!target) fail(origin_of_node("load." + parts[1], loads->get(index)), "a table", describe(*loads->get(index)));
  } else {
    if (!root.contains(parts[0])) root.insert(parts[0], toml::table{});
    target = root.get(parts[0])->as_table();
    if (!target) fail(origin_of_node(parts[0], root.get(parts[0])), "a table", describe(*root.get(parts[0])));
  }
  target->insert_or_assign(parts.back(), value);
  return *canonical;
}

}  // namespace ancfit::case_detail
