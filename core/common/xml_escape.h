// Escaping text for XML and HTML (VTU files, the HTML report): the five predefined entities, so
// the result is safe both as element content and inside a quoted attribute.
#pragma once

#include <string>
#include <string_view>

namespace shellsmooth {

// `text` with & < > " ' replaced by &amp; &lt; &gt; &quot; &#39;.
std::string XmlEscape(std::string_view text);

}  // namespace shellsmooth
