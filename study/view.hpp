// The browser viewer's page (`synergy view`): one self-contained HTML file holding the runs of an
// archive (captured and synthesised arms, targets, hand speed profiles, per-frame distances) and
// the viewer's JavaScript bundle (three.js and OrbitControls with viewer/src, bundled by esbuild;
// see viewer/README.md). Nothing is fetched when the page opens.
//
// Data. Everything from the archive travels as one JSON document in a
// <script type="application/json"> element, with '<', '>' and '&' written as \u escapes so that no
// archive string (a motion id, a tag, the archive's name) can end the element or open markup; the
// page's script sets text only through textContent. Positions, speeds and distances are float32
// little-endian arrays in base64 (trunk frame, metres; speeds in m/s): a 190-frame synthesis of
// five points costs about 16 KB of page.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/archive/archive.hpp>

namespace synergy::study {

struct ViewSelection {
  std::vector<std::string> runs;    ///< run ids; empty: every run that passes the filters below
  std::vector<std::string> models;  ///< keep runs of these models (empty: all)
  std::vector<std::string> iks;     ///< keep runs of these IK optimisers (empty: all)
  std::string motion;               ///< keep only syntheses of this captured motion (empty: all)
  int max_runs = 200;               ///< refuse a selection of more runs
  double max_megabytes = 20.0;      ///< refuse a page larger than this (MB = 10^6 bytes)
};

struct ViewPage {
  std::string html;
  int runs = 0;        ///< runs in the table
  int syntheses = 0;   ///< synthesised motions embedded
  int motions = 0;     ///< captured motions embedded (each once)
  std::size_t data_bytes = 0;    ///< the JSON document's size
  std::size_t bundle_bytes = 0;  ///< the JavaScript bundle's size
};

/// Builds the page for `sel` from `reader`; `title` names the archive in the page (any text: it is
/// escaped). `bundle` is the viewer's JavaScript. Throws InputError naming the problem: an unknown
/// run, a selection that is empty or larger than max_runs (with how to narrow it), a page over
/// max_megabytes, a bundle that contains "</script".
ViewPage build_view_page(const archive::ArchiveReader& reader, const std::string& title, const ViewSelection& sel,
                         const std::string& bundle);

/// The page of `runs` (already selected: sel.runs, models, iks and max_runs are not applied here),
/// with the captured motions of their syntheses looked up by motion id in `captured`.
ViewPage build_view_page(const std::vector<archive::RunRecord>& runs, const std::map<std::string, Motion>& captured,
                         const std::string& title, const ViewSelection& sel, const std::string& bundle);

/// Text safe inside HTML elements and quoted attributes (& < > " ' escaped).
std::string html_escape(std::string_view text);
/// A JSON document made safe inside a <script> element: '<', '>', '&' and U+2028/U+2029 as \u escapes.
std::string script_safe_json(std::string_view json);
/// RFC 4648 base64 of `size` bytes.
std::string base64(const void* data, std::size_t size);

}  // namespace synergy::study
