#pragma once
/// \file dashboard_page.h
/// The dashboard's one page (station::Dashboard serves it at /): HTML, its own script and the libraries
/// given (Debian's dygraphs and Leaflet), all inline.
#include <string>

namespace station {

std::string dashboard_page(const std::string& title, const std::string& dygraphs_js, const std::string& dygraphs_css,
                           const std::string& leaflet_js, const std::string& leaflet_css, bool needs_token);

}  // namespace station
