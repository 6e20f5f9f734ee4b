#pragma once
// Internal: HTML text for the pages. Every value from a request, the index or the store goes
// through esc(); scripts come only from files (/assets/js), data for them in JSON data blocks.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "handlers.hpp"

namespace armtrack::portal::detail {

std::string esc(std::string_view text);
/// printf-style number; "–" for NaN/inf.
std::string num(const char* format, double v);
/// "2026-12-18 12:45 UTC"
std::string when(std::int64_t t_ns);
/// "2026-12-18"
std::string day(std::int64_t t_ns);
/// "12 min 30 s", "45 s"
std::string duration_text(double seconds);
/// A URL path segment, percent-encoded.
std::string url_part(std::string_view text);
/// A JSON data block a script reads: <script type="application/json" id="ID">...</script>, with
/// "<" escaped so that the JSON cannot close the element.
std::string data_block(const std::string& id, const std::string& json);
/// The hidden CSRF field of a form.
std::string csrf_field(const Ctx& c);

struct Page {
  std::string title;
  std::string nav;   ///< which main menu entry is current: "patients", "live", "account", "admin"
  std::string body;  ///< inside <main>
  std::vector<std::string> scripts;  ///< module scripts under /assets/js
};

/// The whole document: header with the menu and the signed-in account, main, footer.
std::string layout(const Ctx& c, const Page& page);

}  // namespace armtrack::portal::detail
