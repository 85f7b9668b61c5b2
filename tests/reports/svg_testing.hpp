// Reading an SVG that Graphviz wrote back with libxml2: the nodes, edges and
// clusters it drew (Graphviz writes each as <g class="node|edge|cluster">),
// their titles and texts, and the colours they are stroked with.
#pragma once

#include <libxml/parser.h>
#include <libxml/xpath.h>
#include <libxml/xpathInternals.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace xpmc::testing {

/// The string values of what `xpath` selects in a parsed document
/// (elements: their text); nothing without a context.
inline std::vector<std::string> xpath_strings(xmlXPathContext* ctx, const std::string& xpath) {
  std::vector<std::string> out;
  if (!ctx) return out;
  std::unique_ptr<xmlXPathObject, decltype(&xmlXPathFreeObject)> r(
      xmlXPathEvalExpression(reinterpret_cast<const xmlChar*>(xpath.c_str()), ctx), xmlXPathFreeObject);
  if (!r || !r->nodesetval) return out;
  for (int i = 0; i < r->nodesetval->nodeNr; ++i) {
    xmlChar* s = xmlNodeGetContent(r->nodesetval->nodeTab[i]);
    out.emplace_back(s ? reinterpret_cast<const char*>(s) : "");
    xmlFree(s);
  }
  return out;
}

class Svg {
 public:
  /// Parses `text`; valid() is false when it is no well-formed SVG.
  explicit Svg(const std::string& text)
      : doc_(xmlReadMemory(text.data(), static_cast<int>(text.size()), "picture.svg", nullptr,
                           XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING)) {
    if (doc_) {
      ctx_.reset(xmlXPathNewContext(doc_.get()));
      xmlXPathRegisterNs(ctx_.get(), reinterpret_cast<const xmlChar*>("s"),
                         reinterpret_cast<const xmlChar*>("http://www.w3.org/2000/svg"));
    }
  }
  bool valid() const {
    if (!doc_) return false;
    const xmlNode* root = xmlDocGetRootElement(doc_.get());
    return root && std::string(reinterpret_cast<const char*>(root->name)) == "svg";
  }
  std::size_t count(const std::string& xpath) const { return strings(xpath).size(); }
  std::size_t nodes() const { return count("//s:g[@class='node']"); }
  std::size_t edges() const { return count("//s:g[@class='edge']"); }
  std::size_t clusters() const { return count("//s:g[@class='cluster']"); }
  /// The string values of what `xpath` selects (elements: their text).
  std::vector<std::string> strings(const std::string& xpath) const { return xpath_strings(ctx_.get(), xpath); }

 private:
  struct DocFree {
    void operator()(xmlDoc* d) const { xmlFreeDoc(d); }
  };
  struct CtxFree {
    void operator()(xmlXPathContext* c) const { xmlXPathFreeContext(c); }
  };
  std::unique_ptr<xmlDoc, DocFree> doc_;
  std::unique_ptr<xmlXPathContext, CtxFree> ctx_;
};

}  // namespace xpmc::testing
