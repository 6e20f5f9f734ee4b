#pragma once
// The session report for physiotherapists: a self-contained HTML page (no scripts, no external
// files: inline CSS and SVG plots) with the metrics and what they mean, the joint angles and the
// wrist path over time, and the data quality; plus the same metrics as JSON for scripts.
#include <armtrack/store/export.hpp>
#include <armtrack/store/metrics.hpp>

#include <string>
#include <string_view>

namespace armtrack::store {

/// The metrics, repetitions and data quality as one JSON object.
std::string metrics_json(const SessionData& data, const SessionMetrics& metrics, const DataQuality& quality);

/// The HTML page as a string.
std::string report_html(const SessionData& data, const SessionMetrics& metrics, const DataQuality& quality);

/// TEXT with & < > " and ' escaped: safe in HTML text and in attribute values quoted either way (the
/// report's and the portal's pages share it).
std::string html_escape(std::string_view text);

/// Writes `text` to `file`; StoreError naming the file when it cannot.
void write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace armtrack::store
