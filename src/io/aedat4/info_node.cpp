// The infoNode's XML: a small parser for the subset DV writes (elements, quoted attributes, text, the five named
// entities, comments, a prolog), and the streams read from its tree.

#include "info_node.hpp"

#include <algorithm>
#include <cctype>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "../percent_header.hpp"

namespace ergbd::detail::aedat4 {
namespace {

struct Element {
    std::string tag;
    std::vector<std::pair<std::string, std::string>> attributes;
    std::string text;
    std::vector<Element> children;

    [[nodiscard]] const std::string* attribute(std::string_view key) const {
        for (const auto& [k, v] : attributes) {
            if (k == key) return &v;
        }
        return nullptr;
    }
    /// The first child <tag key_attribute="value">.
    [[nodiscard]] const Element* child(std::string_view tag_name, std::string_view key_attribute,
                                       std::string_view value) const {
        for (const Element& c : children) {
            const std::string* v = c.attribute(key_attribute);
            if (c.tag == tag_name && v != nullptr && *v == value) return &c;
        }
        return nullptr;
    }
    /// The text of <attr key="key">, or nullptr.
    [[nodiscard]] const std::string* attr_text(std::string_view key) const {
        const Element* a = child("attr", "key", key);
        return a != nullptr ? &a->text : nullptr;
    }
};

class XmlParser {
public:
    explicit XmlParser(std::string_view text) : s_(text) {}

    Element document() {
        skip_misc();
        Element root = element(0);
        skip_misc();
        if (at_ != s_.size()) fail("text after the root element");
        return root;
    }

private:
    static constexpr int kMaxDepth = 32;

    [[noreturn]] void fail(std::string_view what) const {
        throw std::invalid_argument(fmt::format("XML at character {}: {}", at_, what));
    }
    [[nodiscard]] bool starts(std::string_view p) const { return s_.substr(at_).starts_with(p); }
    void skip_space() {
        while (at_ < s_.size() && (s_[at_] == ' ' || s_[at_] == '\t' || s_[at_] == '\r' || s_[at_] == '\n')) ++at_;
    }
    void skip_past(std::string_view end) {
        const std::size_t e = s_.find(end, at_);
        if (e == std::string_view::npos) fail(fmt::format("no closing '{}'", end));
        at_ = e + end.size();
    }
    // Whitespace, comments, the prolog and declarations between elements.
    void skip_misc() {
        for (;;) {
            skip_space();
            if (starts("<!--")) {
                skip_past("-->");
            } else if (starts("<?")) {
                skip_past("?>");
            } else if (starts("<!") && !starts("<![CDATA[")) {
                skip_past(">");
            } else {
                return;
            }
        }
    }
    std::string name() {
        const std::size_t start = at_;
        while (at_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[at_])) || s_[at_] == '_' ||
                                   s_[at_] == '-' || s_[at_] == ':' || s_[at_] == '.')) {
            ++at_;
        }
        if (at_ == start) fail("expected a name");
        return std::string(s_.substr(start, at_ - start));
    }
    void decode_entities(std::string_view raw, std::string& out) const {
        static constexpr std::pair<std::string_view, char> kEntities[] = {
            {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
        for (std::size_t i = 0; i < raw.size();) {
            if (raw[i] != '&') {
                out += raw[i++];
                continue;
            }
            const auto* e = std::find_if(std::begin(kEntities), std::end(kEntities),
                                         [&](const auto& kv) { return raw.substr(i).starts_with(kv.first); });
            if (e == std::end(kEntities)) fail("an entity other than &amp; &lt; &gt; &quot; &apos;");
            out += e->second;
            i += e->first.size();
        }
    }
    Element element(int depth) {
        if (depth > kMaxDepth) fail(fmt::format("elements nested deeper than {}", kMaxDepth));
        if (!starts("<")) fail("expected '<'");
        ++at_;
        Element e;
        e.tag = name();
        for (;;) {
            skip_space();
            if (starts("/>")) {
                at_ += 2;
                return e;
            }
            if (starts(">")) {
                ++at_;
                break;
            }
            std::string key = name();
            skip_space();
            if (!starts("=")) fail("expected '=' after an attribute name");
            ++at_;
            skip_space();
            if (at_ == s_.size() || (s_[at_] != '"' && s_[at_] != '\'')) fail("expected a quoted attribute value");
            const char quote = s_[at_++];
            const std::size_t end = s_.find(quote, at_);
            if (end == std::string_view::npos) fail("an attribute value without its closing quote");
            std::string value;
            decode_entities(s_.substr(at_, end - at_), value);
            at_ = end + 1;
            e.attributes.emplace_back(std::move(key), std::move(value));
        }
        for (;;) {  // content
            const std::size_t lt = s_.find('<', at_);
            if (lt == std::string_view::npos) fail(fmt::format("<{}> is not closed", e.tag));
            decode_entities(s_.substr(at_, lt - at_), e.text);
            at_ = lt;
            if (starts("</")) {
                at_ += 2;
                if (name() != e.tag) fail(fmt::format("a closing tag that does not match <{}>", e.tag));
                skip_space();
                if (!starts(">")) fail("expected '>'");
                ++at_;
                return e;
            }
            if (starts("<![CDATA[")) {
                at_ += 9;
                const std::size_t end = s_.find("]]>", at_);
                if (end == std::string_view::npos) fail("no closing ']]>'");
                e.text.append(s_.substr(at_, end - at_));
                at_ = end + 3;
            } else if (starts("<!--") || starts("<?")) {
                skip_misc();
            } else {
                e.children.push_back(element(depth + 1));
            }
        }
    }

    std::string_view s_;
    std::size_t at_ = 0;
};

std::string trimmed(const std::string& s) {
    const std::size_t b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

int stream_size(const Element& info, std::string_view key, int stream) {
    const std::string* text = info.attr_text(key);
    if (text == nullptr) return 0;
    const std::optional<int> v = parse_int(trimmed(*text));
    if (!v || *v <= 0 || *v > 32767) {
        throw std::invalid_argument(
            fmt::format("stream {} has {} '{}': expected a size from 1 to 32767", stream, key, *text));
    }
    return *v;
}

}  // namespace

std::vector<StreamInfo> parse_info_node(std::string_view xml) {
    const Element root = XmlParser(xml).document();
    if (root.tag != "dv") throw std::invalid_argument(fmt::format("the root element is <{}>: expected <dv>", root.tag));
    const Element* out_info = root.child("node", "name", "outInfo");
    if (out_info == nullptr) throw std::invalid_argument("no <node name=\"outInfo\">: the streams are not named");
    std::vector<StreamInfo> streams;
    for (const Element& node : out_info->children) {
        const std::string* type = node.attr_text("typeIdentifier");
        if (node.tag != "node" || type == nullptr) continue;  // as dv-processing: no type, no stream
        const std::string* id_text = node.attribute("name");
        const std::optional<int> id = id_text != nullptr ? parse_int(*id_text) : std::nullopt;
        if (!id || *id < 0) {
            throw std::invalid_argument(
                fmt::format("a stream node named '{}': expected its stream id", id_text ? *id_text : ""));
        }
        StreamInfo s;
        s.id = *id;
        s.type = trimmed(*type);
        if (const std::string* n = node.attr_text("originalOutputName")) s.name = trimmed(*n);
        if (const Element* info = node.child("node", "name", "info")) {
            if (const std::string* src = info->attr_text("source")) s.source = trimmed(*src);
            s.geometry = {stream_size(*info, "sizeX", s.id), stream_size(*info, "sizeY", s.id)};
            if (!s.geometry.known()) s.geometry = {};
        }
        if (std::any_of(streams.begin(), streams.end(), [&](const StreamInfo& o) { return o.id == s.id; })) {
            throw std::invalid_argument(fmt::format("stream id {} is named twice", s.id));
        }
        streams.push_back(std::move(s));
    }
    std::sort(streams.begin(), streams.end(), [](const StreamInfo& a, const StreamInfo& b) { return a.id < b.id; });
    return streams;
}

}  // namespace ergbd::detail::aedat4
