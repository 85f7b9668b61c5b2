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

/// A parsed XML or HTML document and the XPath queries the tests ask of it.
class XmlQuery {
 public:
  /// Takes `doc` (null: a text that did not parse).
  explicit XmlQuery(xmlDoc* doc) : doc_(doc) {
    if (doc_) ctx_.reset(xmlXPathNewContext(doc_.get()));
  }
  /// The string values of what `xpath` selects (elements: their text).
  std::vector<std::string> strings(const std::string& xpath) const {
    std::vector<std::string> out;
    if (!ctx_) return out;
    std::unique_ptr<xmlXPathObject, decltype(&xmlXPathFreeObject)> r(
        xmlXPathEvalExpression(reinterpret_cast<const xmlChar*>(xpath.c_str()), ctx_.get()), xmlXPathFreeObject);
    if (!r || !r->nodesetval) return out;
    for (int i = 0; i < r->nodesetval->nodeNr; ++i) {
      xmlChar* s = xmlNodeGetContent(r->nodesetval->nodeTab[i]);
      out.emplace_back(s ? reinterpret_cast<const char*>(s) : "");
      xmlFree(s);
    }
    return out;
  }
  std::size_t count(const std::string& xpath) const { return strings(xpath).size(); }

 protected:
  struct DocFree {
    void operator()(xmlDoc* d) const { xmlFreeDoc(d); }
  };
  struct CtxFree {
    void operator()(xmlXPathContext* c) const { xmlXPathFreeContext(c); }
  };
  std::unique_ptr<xmlDoc, DocFree> doc_;
  std::unique_ptr<xmlXPathContext, CtxFree> ctx_;
};

class Svg : public XmlQuery {
 public:
  /// Parses `text`; valid() is false when it is no well-formed SVG.
  explicit Svg(const std::string& text)
      : XmlQuery(xmlReadMemory(text.data(), static_cast<int>(text.size()), "picture.svg", nullptr,
                               XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING)) {
    if (ctx_) {
      xmlXPathRegisterNs(ctx_.get(), reinterpret_cast<const xmlChar*>("s"),
                         reinterpret_cast<const xmlChar*>("http://www.w3.org/2000/svg"));
    }
  }
  bool valid() const {
    if (!doc_) return false;
    const xmlNode* root = xmlDocGetRootElement(doc_.get());
    return root && std::string(reinterpret_cast<const char*>(root->name)) == "svg";
  }
  std::size_t nodes() const { return count("//s:g[@class='node']"); }
  std::size_t edges() const { return count("//s:g[@class='edge']"); }
  std::size_t clusters() const { return count("//s:g[@class='cluster']"); }
};

}  // namespace xpmc::testing
