#include "server/json_body.h"

#include "server/http_util.h"

#include <vector>

namespace sphdrop::server {

namespace {

/// SAX handler that builds nothing: it tracks the open containers and stops at the first one
/// beyond the limit, remembering where it is.
class DepthCheck : public nlohmann::json_sax<json> {
 public:
  explicit DepthCheck(std::size_t max_depth) : max_depth_(max_depth) {}

  bool null() override { return scalar(); }
  bool boolean(bool) override { return scalar(); }
  bool number_integer(number_integer_t) override { return scalar(); }
  bool number_unsigned(number_unsigned_t) override { return scalar(); }
  bool number_float(number_float_t, const string_t&) override { return scalar(); }
  bool string(string_t&) override { return scalar(); }
  bool binary(binary_t&) override { return scalar(); }
  bool start_object(std::size_t) override { return open(false); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    open_.back().key = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const json::exception& e) override {
    syntax_error_ = true;
    const auto* pe = dynamic_cast<const json::parse_error*>(&e);
    detail_ = "the body is not valid JSON: " + std::string(e.what());
    pointer_detail_ = pe ? "not valid JSON at byte " + std::to_string(position) : std::string(e.what());
    return false;
  }

  bool too_deep() const { return too_deep_; }
  bool syntax_error() const { return syntax_error_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& detail() const { return detail_; }
  const std::string& pointer_detail() const { return pointer_detail_; }

 private:
  struct Container {
    bool array = false;
    std::size_t next_index = 0;
    std::string key;
    std::string token;  // this container's reference token in its parent
  };

  /// The reference token of the value that starts now, in the innermost open container.
  std::string token_of_next_value() {
    if (open_.empty()) return "";
    Container& c = open_.back();
    return c.array ? std::to_string(c.next_index++) : pointer_token(c.key);
  }
  bool scalar() {
    token_of_next_value();
    return true;
  }
  bool open(bool array) {
    Container c;
    c.array = array;
    c.token = token_of_next_value();
    if (open_.size() >= max_depth_) {
      too_deep_ = true;
      for (std::size_t i = 1; i < open_.size(); ++i) pointer_ += "/" + open_[i].token;
      pointer_ += "/" + c.token;
      return false;
    }
    open_.push_back(std::move(c));
    return true;
  }
  bool close() {
    open_.pop_back();
    return true;
  }

  std::size_t max_depth_;
  std::vector<Container> open_;
  bool too_deep_ = false, syntax_error_ = false;
  std::string pointer_, detail_, pointer_detail_;
};

}  // namespace

bool parse_json_body(const std::string& text, std::size_t max_depth, json& out, JsonBodyError& error) {
  DepthCheck check(max_depth);
  json::sax_parse(text, &check);
  if (check.too_deep()) {
    error.too_deep = true;
    error.detail = "the body nests arrays and objects deeper than " + std::to_string(max_depth) +
                   " levels";
    error.pointer = check.pointer();
    error.pointer_detail = "nested deeper than " + std::to_string(max_depth) + " levels";
    return false;
  }
  if (check.syntax_error()) {
    error.detail = check.detail();
    error.pointer_detail = check.pointer_detail();
    return false;
  }
  out = json::parse(text);  // valid and shallow: cannot throw or recurse deeply
  return true;
}

}  // namespace sphdrop::server
