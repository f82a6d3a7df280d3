#pragma once
// An HTML page printed to PDF by headless Chromium (`--print-to-pdf`), the way the casting sheet
// becomes a file a technician can print or send. Chromium is optional: without it the page is
// still there to print from any browser, and the result says so.
//
//   find chromium (FLEXCAST_CHROMIUM, else chromium / chromium-browser / google-chrome on PATH)
//        │ none ─► not written, note "print casting_sheet.html from a browser"
//        ▼
//   spawn it in its own process group with a scratch profile ─► exit 0 and PDF there? ─► written
//        │ timeout ─► kill the group ─► not written, note names the timeout

#include <filesystem>
#include <string>

namespace flexcast {

/// Options of print_to_pdf.
struct PdfExportOptions {
  double timeout_s = 90;  ///< Chromium is killed after this long (wall clock)
};

/// How it went.
struct PdfExportResult {
  bool written = false;  ///< the PDF exists
  std::string chromium;  ///< the browser used ("" when none was found)
  std::string note;      ///< for the page when not written: why, and what to do
};

/// The Chromium binary to use: $FLEXCAST_CHROMIUM when set ("" or "none": none), else the first
/// of chromium, chromium-browser, google-chrome on PATH; "" when there is none.
std::string find_chromium();

/// Prints `html` to `pdf` (written atomically) with headless Chromium.
PdfExportResult print_to_pdf(const std::filesystem::path& html, const std::filesystem::path& pdf,
                             const PdfExportOptions& options = {});

}  // namespace flexcast
