// The preview page (preview_writer.h fills it in): client/preview/page.html
// with preview.js and three.js bundled into it, carried in the binary as
// text by a source generated at build time (client/preview/embed.mjs). It is
// there only when the build had npm and node (CIRCUMPLEX_HAVE_PREVIEW_PAGE;
// client/CMakeLists.txt).
#ifndef CIRCUMPLEX_CLIENT_PREVIEW_PREVIEW_PAGE_H_
#define CIRCUMPLEX_CLIENT_PREVIEW_PREVIEW_PAGE_H_

#include <string>
#include <string_view>

namespace circumplex::preview {

// Where the page's data goes (a JSON document, inside a
// <script type="application/json">), once in the template.
inline constexpr std::string_view kDataPlaceholder = "@CIRCUMPLEX_PREVIEW_DATA@";

// The whole page with kDataPlaceholder in it.
std::string PageTemplate();

// "three 0.187.0 (MIT)": the three.js the page carries.
const char* ThreeVersion();

}  // namespace circumplex::preview

#endif  // CIRCUMPLEX_CLIENT_PREVIEW_PREVIEW_PAGE_H_
