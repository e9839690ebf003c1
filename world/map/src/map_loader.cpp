// The strict reader of ARIA .map files (format: maps/README.md). It reads in four passes: the lines
// (header keys, MapInfo and Cairn lines, each scan's LINES and DATA sections), then the MapInfo
// declarations of Speedy's types, then the cairns, then the checks that need the whole map (counts,
// dock vs walls). The first problem found is thrown as a MapError naming its line. Memory and time
// stay proportional to the text, which readMapText bounds (kMaxMapFileBytes).

#include "speedy/world/map_loader.hpp"
#include "speedy/robot/units.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <unordered_set>
#include <vector>

#include "map_text.hpp"
#include "speedy/world/dock_geometry.hpp"

namespace speedy::world {

namespace {

using map_text::formatNumber;
using map_text::SpeedyKind;
using map_text::SpeedyType;

using robot::kDegToRad;

std::string inQuotes(std::string_view text) { return "'" + std::string(text) + "'"; }

// One whitespace-separated token of a line; quotes group words ("Label=Green tape", "") and are
// removed, as ARIA's argument builder does.
struct Token {
  std::string text;
  bool quoted = false;
};

// A "Key=Value" token.
struct Param {
  std::string key;
  std::string value;
};

// A MapInfo or Cairn line kept for the later passes.
struct HeaderRecord {
  int line = 0;
  std::string text;           // the line as read, trimmed
  std::vector<Token> tokens;  // after the "Key:" token
};

// The declaration of one Speedy type.
struct Declaration {
  const SpeedyType* type = nullptr;
  int line = 0;
  std::vector<Param> params;
};

// A header count (NumLines, NumPoints) and where it was given.
struct DeclaredCount {
  long long value = 0;
  int line = 0;
};

// What the reader knows of one scan while it reads: the default one, or one named on Sources:.
struct ScanState {
  std::string prefix;  // of its keys and sections: "" for the default scan
  int named = -1;      // index in LabMap::scans; -1 for the default scan
  bool listed = true;  // the default scan is not, when a Sources: line leaves it out
  std::optional<DeclaredCount> num_points;
  std::optional<DeclaredCount> num_lines;
  int points_section_line = 0;
  int lines_section_line = 0;
  std::size_t points_read = 0;
  std::size_t lines_read = 0;
};

// The section being read.
struct Section {
  std::string name;  // as the map spells it canonically: LINES, DATA, Laser_LINES...
  bool is_lines = true;
  std::size_t scan = 0;  // index into the reader's scans
};

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n\f\v");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n\f\v");
  return text.substr(first, last - first + 1);
}

// The lines of a map text, one at a time; \n, \r\n and a lone \r all end a line. A line longer
// than kMaxMapLineChars is an error naming it, found before the line is looked at.
class LineReader {
 public:
  LineReader(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  // The next line without its line end, or nullopt at the end of the text.
  std::optional<std::string_view> next() {
    if (position_ >= text_.size()) return std::nullopt;
    ++number_;
    const std::size_t end = text_.find_first_of("\r\n", position_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    if (stop - position_ > kMaxMapLineChars) {
      throw MapError(source_, number_,
                     "the line is longer than " + std::to_string(kMaxMapLineChars) +
                         " characters (ARIA's reader cuts longer lines)");
    }
    const std::string_view line = text_.substr(position_, stop - position_);
    position_ = stop;
    if (position_ < text_.size()) {
      if (text_[position_] == '\r' && position_ + 1 < text_.size() &&
          text_[position_ + 1] == '\n') {
        ++position_;
      }
      ++position_;
    }
    return line;
  }

  int number() const { return number_; }

 private:
  std::string_view text_;
  const std::string& source_;
  std::size_t position_ = 0;
  int number_ = 0;
};

bool equalsNoCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

bool startsWithNoCase(std::string_view text, std::string_view prefix) {
  return text.size() >= prefix.size() && equalsNoCase(text.substr(0, prefix.size()), prefix);
}

// The first line: ARIA's map categories, all read by the same rules (maps/README.md).
constexpr std::string_view kCategories[] = {"2D-Map", "2D-Map-Ex", "2D-Map-Ex2", "2D-Map-Ex3",
                                            "2D-Map-Ex4"};

// The keys of one scan, written "<Name>Key:" for a named scan and "Key:" for the default one.
enum class ScanKey {
  kMinPos,
  kMaxPos,
  kLineMinPos,
  kLineMaxPos,
  kNumPoints,
  kNumLines,
  kPointsAreSorted,
  kLinesAreSorted,
  kResolution,
  kDisplay,
};

constexpr std::pair<std::string_view, ScanKey> kScanKeys[] = {
    {"MinPos", ScanKey::kMinPos},
    {"MaxPos", ScanKey::kMaxPos},
    {"LineMinPos", ScanKey::kLineMinPos},
    {"LineMaxPos", ScanKey::kLineMaxPos},
    {"NumPoints", ScanKey::kNumPoints},
    {"NumLines", ScanKey::kNumLines},
    {"PointsAreSorted", ScanKey::kPointsAreSorted},
    {"LinesAreSorted", ScanKey::kLinesAreSorted},
    {"Resolution", ScanKey::kResolution},
    {"Display", ScanKey::kDisplay},
};

// The scan key `key` ends with (any case), if any.
const std::pair<std::string_view, ScanKey>* scanKeySuffix(std::string_view key) {
  for (const auto& entry : kScanKeys) {
    if (key.size() >= entry.first.size() &&
        equalsNoCase(key.substr(key.size() - entry.first.size()), entry.first)) {
      return &entry;
    }
  }
  return nullptr;
}

// A MinPos-like header key.
struct HeaderBound {
  std::string name;  // with its scan's prefix
  ScanKey key = ScanKey::kMinPos;
  Point2 point;
  int line = 0;
  std::string prefix;
};

// Header keys of ARIA's vocabulary that this reader keeps as written and does not use: the other
// info lists, the inactive ("_") copies of info lists and cairns, and a composite map's children.
constexpr std::string_view kKeptAriaKeys[] = {
    "MacroInfo",  "MetaInfo",    "TaskInfo",   "RouteInfo",      "SchedTaskInfo",
    "SchedInfo",  "CairnInfo",   "CustomInfo", "_MapInfo",       "_MacroInfo",
    "_MetaInfo",  "_TaskInfo",   "_RouteInfo", "_SchedTaskInfo", "_SchedInfo",
    "_CairnInfo", "_CustomInfo", "_Cairn",     "ChildCairn"};

// ARIA's own MapInfo parameters, valid on the declaration of any type.
bool isAriaTypeParam(std::string_view key) {
  static constexpr std::string_view kKeys[] = {"Name",   "Label",        "Desc",   "Vis",
                                               "Shape",  "Size",         "Color0", "Color1",
                                               "Color2", "NameRequired", "IsData", "Heading"};
  return std::find(std::begin(kKeys), std::end(kKeys), key) != std::end(kKeys) ||
         key.starts_with("Sim.");
}

// The dock's named dimensions, given on its MapInfo declaration.
struct DockDimension {
  std::string_view key;
  double DockStation::*field;
  bool required;
};

constexpr DockDimension kDockDimensions[] = {
    {"MouthWidth", &DockStation::mouth_width_mm, true},
    {"ContactWidth", &DockStation::contact_width_mm, true},
    {"GuideDepth", &DockStation::guide_depth_mm, true},
    {"EndStopGap", &DockStation::end_stop_gap_mm, true},
    {"GuideThickness", &DockStation::guide_thickness_mm, false},
    {"EndStopSize", &DockStation::end_stop_size_mm, false},
    {"BaseDepth", &DockStation::base_depth_mm, false},
    {"ContactSpring", &DockStation::contact_spring_mm, false},
    {"ContactPadWidth", &DockStation::contact_pad_width_mm, false},
};

// The parameters a Speedy cairn may carry after its geometry, and which of them it must carry.
struct CairnParamRule {
  std::vector<std::string_view> allowed;
  std::vector<std::string_view> required;
};

CairnParamRule cairnParamRule(SpeedyKind kind) {
  switch (kind) {
    case SpeedyKind::kBox: return {{"Height", "Color", "Material"}, {}};
    case SpeedyKind::kColorBox: return {{"Height", "Color"}, {"Height", "Color"}};
    case SpeedyKind::kFloorPatch: return {{"Color"}, {"Color"}};
    case SpeedyKind::kGreenTape: return {{"Color"}, {}};
    case SpeedyKind::kYellowTape: return {{"Width", "Color"}, {"Width"}};
    case SpeedyKind::kDock: return {{}, {}};
  }
  return {};
}

std::string joined(const std::vector<std::string_view>& names) {
  std::string result;
  for (const auto& name : names) {
    if (!result.empty()) result += ", ";
    result += name;
  }
  return result;
}

// Does the segment pass through the inside of the box (not merely touch its boundary)?
bool segmentEntersBox(const Segment& segment, const OrientedBox& box) {
  constexpr double kTouchTolerance_mm = 0.5;
  const double c = std::cos(box.heading_deg * kDegToRad);
  const double s = std::sin(box.heading_deg * kDegToRad);
  auto local = [&](Point2 p) {
    const double dx = p.x_mm - box.center.x_mm;
    const double dy = p.y_mm - box.center.y_mm;
    return Point2{c * dx + s * dy, -s * dx + c * dy};
  };
  const Point2 a = local(segment.a);
  const Point2 b = local(segment.b);
  const double half[2] = {box.length_mm / 2.0 - kTouchTolerance_mm,
                          box.width_mm / 2.0 - kTouchTolerance_mm};
  if (half[0] <= 0.0 || half[1] <= 0.0) return false;
  // Liang-Barsky clipping of a + t (b - a), t in [0, 1], against the shrunk box.
  double t0 = 0.0;
  double t1 = 1.0;
  const double start[2] = {a.x_mm, a.y_mm};
  const double delta[2] = {b.x_mm - a.x_mm, b.y_mm - a.y_mm};
  for (int axis = 0; axis < 2; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      // Inside where sign * (start + t delta) <= half.
      const double p = sign * delta[axis];
      const double q = half[axis] - sign * start[axis];
      if (p == 0.0) {
        if (q < 0.0) return false;
      } else if (p < 0.0) {
        t0 = std::max(t0, q / p);
      } else {
        t1 = std::min(t1, q / p);
      }
    }
  }
  return t0 < t1;
}

// The first line names the format; checked before anything else is read.
std::string mapCategory(std::string_view first_line, const std::string& source) {
  std::string_view first = first_line;
  if (first.starts_with("\xEF\xBB\xBF")) first = first.substr(3);  // UTF-8 byte-order mark
  first = trim(first);
  const std::string expected =
      "expected the map format '2D-Map' (or ARIA's extended 2D-Map-Ex, 2D-Map-Ex2, 2D-Map-Ex3, "
      "2D-Map-Ex4) on the first line, found ";
  if (first.empty()) throw MapError(source, 1, expected + "an empty line");
  for (const std::string_view known : kCategories) {
    if (first == known) return std::string(known);
  }
  throw MapError(source, 1, expected + inQuotes(first));
}

class MapParser {
 public:
  explicit MapParser(std::string source) : source_(std::move(source)) {}

  LabMap parse(std::string_view text) {
    map_.source = source_;
    readLines(text);
    readDeclarations();
    readCairns();
    std::stable_sort(map_.other_cairns.begin(), map_.other_cairns.end(),
                     [](const OtherCairn& a, const OtherCairn& b) { return a.line < b.line; });
    checkWholeMap();
    computeBounds();
    return std::move(map_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw MapError(source_, line, message);
  }

  // ---- tokens and numbers ----

  std::vector<Token> tokenize(std::string_view text, int line) const {
    std::vector<Token> tokens;
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      if (i >= text.size()) break;
      Token token;
      bool in_quotes = false;
      while (i < text.size() && (in_quotes || (text[i] != ' ' && text[i] != '\t'))) {
        if (text[i] == '"') {
          in_quotes = !in_quotes;
          token.quoted = true;
        } else {
          token.text += text[i];
        }
        ++i;
      }
      if (in_quotes) fail(line, "unterminated quote in " + inQuotes(trim(text)));
      tokens.push_back(std::move(token));
    }
    return tokens;
  }

  // A finite decimal number; `what` names the value in the message ("x1 of a LINES segment").
  double number(std::string_view token, int line, const std::string& what) const {
    double value = 0.0;
    const char* begin = token.data();
    const char* end = token.data() + token.size();
    if (!token.empty() && token[0] == '+') ++begin;  // from_chars does not take a leading '+'
    const auto result = std::from_chars(begin, end, value);
    if (token.empty() || result.ptr != end || result.ec == std::errc::invalid_argument) {
      fail(line, "malformed number " + inQuotes(token) + " (" + what + ")");
    }
    if (result.ec == std::errc::result_out_of_range || !std::isfinite(value)) {
      fail(line, inQuotes(token) + " is not a finite number (" + what + ")");
    }
    if (std::abs(value) > kMaxMapNumber) {
      fail(line, inQuotes(token) + " is out of range: numbers in a map are limited to +-" +
                     std::to_string(static_cast<long long>(kMaxMapNumber)) + " (" + what + ")");
    }
    return value;
  }

  long long count(std::string_view token, int line, const std::string& key) const {
    long long value = 0;
    const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
    if (token.empty() || result.ec != std::errc() || result.ptr != token.data() + token.size() ||
        value < 0) {
      fail(line, key + " must be a whole number of entries, found " + inQuotes(token));
    }
    return value;
  }

  std::vector<Param> params(const std::vector<Token>& tokens, std::size_t first, int line,
                            const std::string& owner) const {
    std::vector<Param> result;
    std::unordered_set<std::string> keys;
    for (std::size_t i = first; i < tokens.size(); ++i) {
      const std::string& text = tokens[i].text;
      const auto equals = text.find('=');
      if (equals == std::string::npos || equals == 0) {
        fail(line, "expected Key=Value on the " + owner + ", found " + inQuotes(text));
      }
      Param param{text.substr(0, equals), text.substr(equals + 1)};
      if (!keys.insert(param.key).second) fail(line, param.key + " is given twice on the " + owner);
      result.push_back(std::move(param));
    }
    return result;
  }

  static const Param* findParam(const std::vector<Param>& params, std::string_view key) {
    for (const Param& param : params) {
      if (param.key == key) return &param;
    }
    return nullptr;
  }

  RgbColor color(const Param& param, int line) const {
    const auto value = map_text::parseColor(param.value);
    if (!value)
      fail(line, "malformed colour " + inQuotes(param.value) + " for " + param.key +
                     " (expected 0xRRGGBB)");
    return *value;
  }

  // ---- pass 1: lines ----

  void readLines(std::string_view text) {
    LineReader reader(text, source_);
    const std::optional<std::string_view> first = reader.next();
    if (!first) fail(1, "empty file: expected '2D-Map' on the first line");
    map_.category = mapCategory(*first, source_);
    scans_.push_back(ScanState{});  // the default scan, until a Sources: line says otherwise

    while (const std::optional<std::string_view> next = reader.next()) {
      const int line = reader.number();
      const std::string_view content = trim(*next);
      if (content.empty() || content[0] == ';') continue;  // ';' starts a comment (header only)
      std::vector<Token> tokens = tokenize(content, line);
      const std::string& head = tokens[0].text;

      const auto colon = head.find(':');
      const bool is_header_line = !tokens[0].quoted && colon != std::string::npos && colon > 0;
      if (is_header_line) {
        if (section_ != nullptr) {
          fail(line, "header line " + inQuotes(head.substr(0, colon + 1)) + " after the " +
                         section_->name + " section (header lines come first)");
        }
        // "Key: value" and "Key:value" both occur; split the key off the first token.
        std::string key = head.substr(0, colon);
        std::string rest_of_first = head.substr(colon + 1);
        tokens.erase(tokens.begin());
        if (!rest_of_first.empty()) tokens.insert(tokens.begin(), Token{rest_of_first, false});
        readHeaderLine(key, std::move(tokens), content, line);
        continue;
      }

      const bool starts_like_a_word = std::isalpha(static_cast<unsigned char>(head[0])) != 0;
      if (tokens.size() == 1 && !tokens[0].quoted && starts_like_a_word) {
        startSection(head, line);
        continue;
      }
      if (section_ == nullptr) {
        fail(line, "expected a 'Key: value' header line or a LINES or DATA section, found " +
                       inQuotes(content));
      }
      if (section_->is_lines) {
        readWall(tokens, line);
      } else {
        readPoint(tokens, line);
      }
    }
  }

  void startSection(const std::string& name, int line) {
    for (std::size_t index = 0; index < scans_.size(); ++index) {
      ScanState& scan = scans_[index];
      if (!scan.listed) continue;
      for (const bool is_lines : {true, false}) {
        const std::string section_name = sectionName(scan, is_lines);
        if (!equalsNoCase(name, section_name)) continue;
        int& start = is_lines ? scan.lines_section_line : scan.points_section_line;
        if (start != 0) {
          fail(line, "a second " + section_name + " section (the first starts on line " +
                         std::to_string(start) + ")");
        }
        start = line;
        current_section_ = {section_name, is_lines, index};
        section_ = &current_section_;
        return;
      }
    }
    std::string known;
    for (const ScanState& scan : scans_) {
      if (!scan.listed) continue;
      known +=
          (known.empty() ? "" : ", ") + sectionName(scan, true) + ", " + sectionName(scan, false);
    }
    fail(line, "unknown section " + inQuotes(name) +
                   (map_.sources.empty() ? std::string(" (an ARIA map has LINES and DATA sections)")
                                         : " (this map's scans have " + known + ")"));
  }

  static std::string sectionName(const ScanState& scan, bool is_lines) {
    if (scan.named < 0) return is_lines ? "LINES" : "DATA";
    return scan.prefix + (is_lines ? "_LINES" : "_DATA");
  }

  void readHeaderLine(const std::string& key, std::vector<Token> tokens, std::string_view content,
                      int line) {
    if (equalsNoCase(key, "Cairn") || equalsNoCase(key, "MapInfo")) {
      if (tokens.empty()) fail(line, key + " line is empty");
      HeaderRecord record{line, std::string(content), std::move(tokens)};
      (equalsNoCase(key, "Cairn") ? cairns_ : map_infos_).push_back(std::move(record));
      return;
    }
    for (const std::string_view kept : kKeptAriaKeys) {
      if (equalsNoCase(key, kept)) {
        keep(std::string(kept), content, line);
        return;
      }
    }
    if (equalsNoCase(key, "Sources")) {
      readSources(tokens, line);
      return;
    }
    if (equalsNoCase(key, "OriginLatLongAlt")) {
      onlyOnce("OriginLatLongAlt", line);
      if (!tokens.empty() && tokens.size() != 3) {
        fail(line,
             "OriginLatLongAlt needs 3 numbers (latitude longitude altitude) or none, found " +
                 std::to_string(tokens.size()) + " values");
      }
      static const char* kParts[] = {"latitude", "longitude", "altitude"};
      for (std::size_t i = 0; i < tokens.size(); ++i) {
        number(tokens[i].text, line, std::string("OriginLatLongAlt ") + kParts[i]);
      }
      keep("OriginLatLongAlt", content, line);
      return;
    }
    readScanKey(key, std::move(tokens), content, line);
  }

  void keep(const std::string& key, std::string_view content, int line) {
    map_.other_cairns.push_back({key + ":", std::string(content), line});
  }

  void onlyOnce(const std::string& key, int line) {
    if (const auto earlier = header_key_lines_.find(key); earlier != header_key_lines_.end()) {
      fail(line, key + " is given twice (first on line " + std::to_string(earlier->second) + ")");
    }
    header_key_lines_[key] = line;
  }

  // Sources: the scans of an extended map; "" and SickLaser name the default scan (plain keys,
  // LINES and DATA), any other name a scan with its own keys and sections.
  void readSources(const std::vector<Token>& tokens, int line) {
    onlyOnce("Sources", line);
    // Scan keys read so far were taken as the default scan's: the list must come first.
    for (const auto& [key, key_line] : header_key_lines_) {
      if (key != "Sources" && key != "OriginLatLongAlt") {
        fail(line, "Sources: must come before the scans' keys (" + key + " is on line " +
                       std::to_string(key_line) + ")");
      }
    }
    if (tokens.empty()) fail(line, "Sources: needs at least one scan name");
    scans_.front().listed = false;
    std::unordered_set<std::string> seen;
    for (const Token& token : tokens) {
      std::string folded = token.text;
      for (char& c : folded) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (!seen.insert(folded).second) {
        fail(line, "scan " + inQuotes(token.text) + " is listed twice on the Sources: line");
      }
      if (token.text.empty() && tokens.size() > 1) {
        fail(line, "an empty scan name is allowed only as the only one on the Sources: line");
      }
      map_.sources.push_back(token.text);
      if (token.text.empty() || equalsNoCase(token.text, "SickLaser")) {
        scans_.front().listed = true;
        continue;
      }
      const bool letters = std::all_of(token.text.begin(), token.text.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
      });
      if (!letters || !std::isalpha(static_cast<unsigned char>(token.text[0]))) {
        fail(line, "scan name " + inQuotes(token.text) +
                       " must be a word (letters, digits, '_'): it starts its keys and sections");
      }
      ScanState scan;
      scan.prefix = token.text;
      scan.named = static_cast<int>(map_.scans.size());
      map_.scans.push_back(NamedScan{token.text, {}, {}});
      scans_.push_back(std::move(scan));
    }
    sources_line_ = line;
  }

  // A key of one scan: "MinPos" of the default scan, "LaserMinPos" of the scan named Laser.
  void readScanKey(const std::string& key, std::vector<Token> tokens, std::string_view content,
                   int line) {
    ScanState* scan = nullptr;
    const std::pair<std::string_view, ScanKey>* scan_key = nullptr;
    for (std::size_t i = scans_.size(); i-- > 0;) {  // named scans first: their keys are longer
      ScanState& candidate = scans_[i];
      if (!candidate.listed || !startsWithNoCase(key, candidate.prefix)) continue;
      for (const auto& entry : kScanKeys) {
        if (equalsNoCase(std::string_view(key).substr(candidate.prefix.size()), entry.first)) {
          scan = &candidate;
          scan_key = &entry;
          break;
        }
      }
      if (scan != nullptr) break;
    }
    if (scan == nullptr) {
      const auto* suffix = scanKeySuffix(key);
      if (suffix != nullptr && key.size() == suffix->first.size()) {
        fail(line, std::string(suffix->first) +
                       " belongs to the default scan, which the Sources: line (line " +
                       std::to_string(sources_line_) + ") does not list");
      }
      if (suffix != nullptr) {
        fail(line, "unknown header key " + inQuotes(key) + " (no scan " +
                       inQuotes(key.substr(0, key.size() - suffix->first.size())) +
                       " on a Sources: line)");
      }
      fail(line, "unknown header key " + inQuotes(key));
    }
    const std::string name = scan->prefix + std::string(scan_key->first);
    onlyOnce(name, line);

    auto expect = [&](std::size_t n, const std::string& form) {
      if (tokens.size() != n) {
        fail(line, name + " needs " + form + ", found " + std::to_string(tokens.size()) + " value" +
                       (tokens.size() == 1 ? "" : "s"));
      }
    };
    switch (scan_key->second) {
      case ScanKey::kMinPos:
      case ScanKey::kMaxPos:
      case ScanKey::kLineMinPos:
      case ScanKey::kLineMaxPos: {
        expect(2, "2 numbers (x y)");
        const Point2 point{number(tokens[0].text, line, name + " x"),
                           number(tokens[1].text, line, name + " y")};
        header_bounds_.push_back({name, scan_key->second, point, line, scan->prefix});
        break;
      }
      case ScanKey::kNumPoints:
      case ScanKey::kNumLines:
        expect(1, "1 whole number");
        (scan_key->second == ScanKey::kNumLines ? scan->num_lines : scan->num_points) =
            DeclaredCount{count(tokens[0].text, line, name), line};
        break;
      case ScanKey::kResolution:
        expect(1, "1 number (mm)");
        if (number(tokens[0].text, line, name) <= 0.0) fail(line, name + " must be positive");
        keep(name, content, line);
        break;
      case ScanKey::kPointsAreSorted:
      case ScanKey::kLinesAreSorted: {
        expect(1, "true or false");
        const std::string& flag = tokens[0].text;
        if (!equalsNoCase(flag, "true") && !equalsNoCase(flag, "false") && flag != "1" &&
            flag != "0") {
          fail(line, name + " must be true or false (or 1 or 0), found " + inQuotes(flag));
        }
        keep(name, content, line);
        break;
      }
      case ScanKey::kDisplay:
        if (tokens.empty()) fail(line, name + " needs a value");
        keep(name, content, line);
        break;
    }
  }

  void readWall(const std::vector<Token>& tokens, int line) {
    const std::string section = current_section_.name;
    if (tokens.size() != 4) {
      fail(line, "a " + section + " entry needs 4 numbers (x1 y1 x2 y2), found " +
                     std::to_string(tokens.size()) + " values");
    }
    static const char* kNames[] = {"x1", "y1", "x2", "y2"};
    double v[4];
    for (int i = 0; i < 4; ++i)
      v[i] = number(tokens[i].text, line, std::string(kNames[i]) + " of a " + section + " segment");
    if (v[0] == v[2] && v[1] == v[3]) fail(line, "wall segment has zero length");
    const Segment wall{{v[0], v[1]}, {v[2], v[3]}};
    map_.walls.push_back(wall);
    wall_lines_.push_back(line);
    ScanState& scan = scans_[current_section_.scan];
    ++scan.lines_read;
    if (scan.named >= 0) map_.scans[scan.named].lines.push_back(wall);
  }

  void readPoint(const std::vector<Token>& tokens, int line) {
    const std::string section = current_section_.name;
    if (tokens.size() != 2) {
      fail(line, "a " + section + " entry needs 2 numbers (x y), found " +
                     std::to_string(tokens.size()) + " values");
    }
    const Point2 point{number(tokens[0].text, line, "x of a " + section + " point"),
                       number(tokens[1].text, line, "y of a " + section + " point")};
    ScanState& scan = scans_[current_section_.scan];
    ++scan.points_read;
    (scan.named >= 0 ? map_.scans[scan.named].points : map_.points).push_back(point);
  }

  // ---- pass 2: MapInfo declarations ----

  void readDeclarations() {
    for (const HeaderRecord& record : map_infos_) {
      const std::string& type_class = record.tokens[0].text;
      // Other tools' declarations are kept as written, whatever their form.
      const auto name_token =
          std::find_if(record.tokens.begin() + 1, record.tokens.end(),
                       [](const Token& token) { return token.text.starts_with("Name="); });
      if (name_token == record.tokens.end() ||
          !name_token->text.substr(5).starts_with(map_text::kSpeedyPrefix)) {
        map_.other_cairns.push_back({"MapInfo:", record.text, record.line});
        continue;
      }
      const std::vector<Param> declared =
          params(record.tokens, 1, record.line, "MapInfo " + type_class + " line");
      const SpeedyType* type = knownSpeedyType(findParam(declared, "Name")->value, record.line);
      if (type_class != type->map_info_class) {
        fail(record.line, std::string(type->name) + " must be declared as a " +
                              std::string(type->map_info_class) + ", not a " + type_class);
      }
      if (const auto earlier = declarations_.find(type->kind); earlier != declarations_.end()) {
        fail(record.line, std::string(type->name) + " is declared twice (first on line " +
                              std::to_string(earlier->second.line) + ")");
      }
      for (const Param& param : declared) {
        const bool is_dimension =
            type->kind == SpeedyKind::kDock &&
            std::any_of(std::begin(kDockDimensions), std::end(kDockDimensions),
                        [&](const DockDimension& d) { return d.key == param.key; });
        if (!is_dimension && !isAriaTypeParam(param.key)) {
          fail(record.line, "unknown parameter " + inQuotes(param.key) + " on the " +
                                std::string(type->name) + " declaration" +
                                (type->kind == SpeedyKind::kDock
                                     ? " (dock dimensions: MouthWidth, ContactWidth, "
                                       "GuideDepth, EndStopGap, GuideThickness, "
                                       "EndStopSize, BaseDepth, ContactSpring, "
                                       "ContactPadWidth)"
                                     : ""));
        }
      }
      declarations_[type->kind] = {type, record.line, declared};
    }
  }

  const SpeedyType* knownSpeedyType(const std::string& name, int line) const {
    const SpeedyType* type = map_text::findSpeedyType(name);
    if (type == nullptr) {
      std::vector<std::string_view> names;
      for (const SpeedyType& known : map_text::kSpeedyTypes) names.push_back(known.name);
      fail(line, "unknown Speedy type " + inQuotes(name) + " (known: " + joined(names) + ")");
    }
    return type;
  }

  // ---- pass 3: cairns ----

  void readCairns() {
    for (const HeaderRecord& record : cairns_) {
      const std::string& type_name = record.tokens[0].text;
      if (type_name == "RobotHome") {
        readRobotHome(record);
        continue;
      }
      if (type_name == "ForbiddenLine" || type_name == "ForbiddenArea") {
        readForbidden(record);
        // Kept as written too: the map writer writes other tools' cairns back from there.
        map_.other_cairns.push_back({type_name, record.text, record.line});
        continue;
      }
      if (!type_name.starts_with(map_text::kSpeedyPrefix)) {
        map_.other_cairns.push_back({type_name, record.text, record.line});
        continue;
      }
      const SpeedyType* type = knownSpeedyType(type_name, record.line);
      if (declarations_.find(type->kind) == declarations_.end()) {
        fail(record.line, "cairn type " + type_name +
                              " is used without its declaration (MapInfo: " +
                              std::string(type->map_info_class) + " Name=" + type_name + " ...)");
      }
      readSpeedyCairn(*type, record);
    }
  }

  // The fields every cairn has: Type X Y Theta "" ICON "Label".
  struct CairnPose {
    robot::Pose2D pose;
    std::string label;
  };

  CairnPose cairnPose(const HeaderRecord& record) const {
    const std::string& type = record.tokens[0].text;
    if (record.tokens.size() < 7) {
      fail(record.line, type + " cairn needs at least Type X Y Theta \"\" ICON \"Label\", found " +
                            std::to_string(record.tokens.size()) + " fields");
    }
    CairnPose result;
    result.pose.x_mm = number(record.tokens[1].text, record.line, "X of the " + type + " cairn");
    result.pose.y_mm = number(record.tokens[2].text, record.line, "Y of the " + type + " cairn");
    result.pose.heading_deg =
        number(record.tokens[3].text, record.line, "Theta of the " + type + " cairn");
    result.label = record.tokens[6].text;
    return result;
  }

  // The four numbers after the label (corners of a rectangle, ends of a line).
  std::array<double, 4> fromTo(const HeaderRecord& record, const std::string& what) const {
    const std::string& type = record.tokens[0].text;
    if (record.tokens.size() < 11) {
      fail(record.line, type + " cairn needs its " + what + " x1 y1 x2 y2 after the label");
    }
    static const char* kNames[] = {"x1", "y1", "x2", "y2"};
    std::array<double, 4> values{};
    for (int i = 0; i < 4; ++i) {
      values[i] = number(record.tokens[7 + i].text, record.line,
                         std::string(kNames[i]) + " of the " + type + " cairn");
    }
    return values;
  }

  // ARIA's rectangle: corners (x1 y1) (x2 y2) in a frame rotated by Theta about the map origin (see
  // ArMapObject). Either corner order is accepted.
  OrientedBox rectangle(const HeaderRecord& record, double theta_deg) const {
    const auto [x1, y1, x2, y2] = fromTo(record, "corners");
    const double c = std::cos(theta_deg * kDegToRad);
    const double s = std::sin(theta_deg * kDegToRad);
    const double cx = (x1 + x2) / 2.0;
    const double cy = (y1 + y2) / 2.0;
    OrientedBox box;
    box.center = {c * cx - s * cy, s * cx + c * cy};
    box.heading_deg = theta_deg;
    box.length_mm = std::abs(x2 - x1);
    box.width_mm = std::abs(y2 - y1);
    if (box.length_mm <= 0.0 || box.width_mm <= 0.0) {
      fail(record.line, record.tokens[0].text + " rectangle has non-positive size " +
                            formatNumber(box.length_mm) + " x " + formatNumber(box.width_mm) +
                            " mm (corners " + formatNumber(x1) + " " + formatNumber(y1) + " " +
                            formatNumber(x2) + " " + formatNumber(y2) + ")");
    }
    return box;
  }

  std::vector<Param> cairnParams(const SpeedyType& type, const HeaderRecord& record,
                                 std::size_t first) const {
    const std::string owner = std::string(type.name) + " cairn";
    if (type.kind == SpeedyKind::kDock && record.tokens.size() > first) {
      fail(record.line,
           "unexpected " + inQuotes(record.tokens[first].text) +
               " after the SpeedyDock label: the dock's dimensions go on its MapInfo declaration");
    }
    std::vector<Param> result = params(record.tokens, first, record.line, owner);
    const CairnParamRule rule = cairnParamRule(type.kind);
    for (const Param& param : result) {
      if (std::find(rule.allowed.begin(), rule.allowed.end(), param.key) == rule.allowed.end()) {
        fail(record.line, "unknown parameter " + inQuotes(param.key) + " on the " + owner +
                              " (allowed: " + joined(rule.allowed) + ")");
      }
    }
    for (const std::string_view key : rule.required) {
      if (findParam(result, key) == nullptr) {
        fail(record.line,
             owner + " needs " + std::string(key) + "=" + (key == "Color" ? "0xRRGGBB" : "<mm>"));
      }
    }
    return result;
  }

  double positiveParam(const Param& param, int line, const std::string& owner) const {
    const double value = number(param.value, line, param.key + " of the " + owner);
    if (value <= 0.0)
      fail(line, owner + " " + param.key + " must be positive, found " + param.value + " mm");
    return value;
  }

  void checkSingle(const char* what, std::optional<int>& first_line,
                   const HeaderRecord& record) const {
    if (first_line) {
      fail(record.line, "a second " + record.tokens[0].text + " cairn (the first is on line " +
                            std::to_string(*first_line) + "); a map holds one " + what);
    }
    first_line = record.line;
  }

  void readSpeedyCairn(const SpeedyType& type, const HeaderRecord& record) {
    const CairnPose base = cairnPose(record);
    const std::string owner = std::string(type.name) + " cairn";
    const bool has_geometry = type.kind != SpeedyKind::kDock;
    const std::vector<Param> extra = cairnParams(type, record, has_geometry ? 11 : 7);
    const Param* color_param = findParam(extra, "Color");
    const Param* height_param = findParam(extra, "Height");

    switch (type.kind) {
      case SpeedyKind::kBox: {
        BoxObstacle box;
        box.label = base.label;
        box.footprint = rectangle(record, base.pose.heading_deg);
        if (height_param) box.height_mm = positiveParam(*height_param, record.line, owner);
        if (color_param) box.color = color(*color_param, record.line);
        if (const Param* material = findParam(extra, "Material")) {
          if (material->value != "fabric" && material->value != "hard") {
            fail(record.line, owner + " Material must be fabric or hard, found " + material->value);
          }
          box.fabric = material->value == "fabric";
        }
        const Param* reflect = findParam(declarations_.at(type.kind).params, "Sim.SonarReflect");
        box.sonar_reflects = reflect == nullptr || reflect->value != "no";
        box.line = record.line;
        map_.obstacles.push_back(std::move(box));
        break;
      }
      case SpeedyKind::kColorBox:
      case SpeedyKind::kFloorPatch: {
        Distractor distractor;
        distractor.label = base.label;
        distractor.footprint = rectangle(record, base.pose.heading_deg);
        distractor.solid = type.kind == SpeedyKind::kColorBox;
        distractor.height_mm =
            height_param ? positiveParam(*height_param, record.line, owner) : 0.0;
        distractor.color = color(*color_param, record.line);
        distractor.line = record.line;
        map_.distractors.push_back(std::move(distractor));
        break;
      }
      case SpeedyKind::kGreenTape: {
        checkSingle("green rectangle", green_line_, record);
        GreenTape green;
        green.area = rectangle(record, base.pose.heading_deg);
        if (color_param) green.color = color(*color_param, record.line);
        green.line = record.line;
        map_.green = green;
        break;
      }
      case SpeedyKind::kYellowTape: {
        checkSingle("yellow strip", yellow_line_, record);
        if (base.pose.heading_deg != 0.0) {
          fail(record.line,
               "SpeedyYellowTape is a line: its Theta must be 0, found " + record.tokens[3].text);
        }
        const auto [x1, y1, x2, y2] = fromTo(record, "ends");
        YellowStrip yellow;
        yellow.start = {x1, y1};
        yellow.end = {x2, y2};
        if (x1 == x2 && y1 == y2) fail(record.line, "SpeedyYellowTape line has zero length");
        yellow.width_mm = positiveParam(*findParam(extra, "Width"), record.line, owner);
        if (color_param) yellow.color = color(*color_param, record.line);
        yellow.line = record.line;
        map_.yellow = yellow;
        break;
      }
      case SpeedyKind::kDock: {
        checkSingle("docking station", dock_line_, record);
        DockStation dock;
        dock.contact_pose = base.pose;
        const Declaration& declaration = declarations_.at(type.kind);
        for (const DockDimension& dimension : kDockDimensions) {
          const Param* param = findParam(declaration.params, dimension.key);
          if (param == nullptr) {
            if (dimension.required) {
              fail(declaration.line,
                   "the SpeedyDock declaration needs " + std::string(dimension.key) + "=<mm>");
            }
            continue;
          }
          dock.*dimension.field =
              number(param->value, declaration.line, param->key + " of the SpeedyDock declaration");
        }
        if (const std::string problem = dockDimensionProblem(dock); !problem.empty()) {
          fail(declaration.line, "SpeedyDock " + problem);
        }
        deriveDockGeometry(dock);
        dock.line = record.line;
        map_.dock = dock;
        break;
      }
    }
  }

  // ARIA's ForbiddenLine (x1 y1 x2 y2: its ends) and ForbiddenArea (a rectangle, as every cairn
  // rectangle: corners x1 y1 x2 y2 rotated by Theta about the map's origin).
  void readForbidden(const HeaderRecord& record) {
    const CairnPose base = cairnPose(record);
    if (record.tokens[0].text == "ForbiddenLine") {
      const auto [x1, y1, x2, y2] = fromTo(record, "ends");
      if (x1 == x2 && y1 == y2) {
        fail(record.line,
             "ForbiddenLine cairn has both ends at " + formatNumber(x1) + " " + formatNumber(y1));
      }
      map_.forbidden_lines.push_back({{x1, y1}, {x2, y2}});
    } else {
      map_.forbidden_areas.push_back(rectangle(record, base.pose.heading_deg));
    }
  }

  void readRobotHome(const HeaderRecord& record) {
    if (map_.home) {  // ARIA maps may hold several possible starts; the first is the default
      map_.other_cairns.push_back({"RobotHome", record.text, record.line});
      return;
    }
    const CairnPose base = cairnPose(record);
    if (record.tokens.size() >= 11) {  // ARIA also allows a home area: start at its centre
      const OrientedBox area = rectangle(record, base.pose.heading_deg);
      map_.home = robot::Pose2D{area.center.x_mm, area.center.y_mm, base.pose.heading_deg};
    } else {
      map_.home = base.pose;
    }
  }

  // ---- pass 4: whole-map checks ----

  void checkWholeMap() const {
    for (const ScanState& scan : scans_) {
      auto checkCount = [&](const std::optional<DeclaredCount>& declared, std::size_t found,
                            ScanKey key, bool is_lines, const char* noun) {
        if (!declared || static_cast<std::size_t>(declared->value) == found) return;
        std::string key_name;
        for (const auto& entry : kScanKeys) {
          if (entry.second == key) key_name = scan.prefix + std::string(entry.first);
        }
        fail(declared->line, key_name + " is " + std::to_string(declared->value) + " but the " +
                                 sectionName(scan, is_lines) + " section holds " +
                                 std::to_string(found) + " " + noun);
      };
      checkCount(scan.num_lines, scan.lines_read, ScanKey::kNumLines, true, "segments");
      checkCount(scan.num_points, scan.points_read, ScanKey::kNumPoints, false, "points");
    }

    for (const auto& [min_key, max_key] : {std::pair{ScanKey::kMinPos, ScanKey::kMaxPos},
                                           std::pair{ScanKey::kLineMinPos, ScanKey::kLineMaxPos}}) {
      for (const HeaderBound& max : header_bounds_) {
        if (max.key != max_key) continue;
        for (const HeaderBound& min : header_bounds_) {
          if (min.key != min_key || min.prefix != max.prefix) continue;
          if (min.point.x_mm > max.point.x_mm || min.point.y_mm > max.point.y_mm) {
            fail(max.line, min.name + " (" + formatNumber(min.point.x_mm) + " " +
                               formatNumber(min.point.y_mm) + ") exceeds " + max.name + " (" +
                               formatNumber(max.point.x_mm) + " " + formatNumber(max.point.y_mm) +
                               ")");
          }
        }
      }
    }

    if (map_.dock) {
      static const char* kSides[] = {"left", "right"};
      for (int side = 0; side < 2; ++side) {
        for (std::size_t i = 0; i < map_.walls.size(); ++i) {
          if (!segmentEntersBox(map_.walls[i], map_.dock->guides[side])) continue;
          const Segment& wall = map_.walls[i];
          fail(map_.dock->line,
               std::string("the dock's ") + kSides[side] +
                   " guide overlaps the wall segment on line " + std::to_string(wall_lines_[i]) +
                   " (" + formatNumber(wall.a.x_mm) + " " + formatNumber(wall.a.y_mm) + " " +
                   formatNumber(wall.b.x_mm) + " " + formatNumber(wall.b.y_mm) + ")");
        }
      }
    }
  }

  // MinPos/MaxPos (and LineMinPos/LineMaxPos) when given, grown to hold everything in the map.
  void computeBounds() {
    double min_x = std::numeric_limits<double>::infinity();
    double min_y = min_x;
    double max_x = -min_x;
    double max_y = -min_x;
    auto add = [&](Point2 p) {
      min_x = std::min(min_x, p.x_mm);
      min_y = std::min(min_y, p.y_mm);
      max_x = std::max(max_x, p.x_mm);
      max_y = std::max(max_y, p.y_mm);
    };
    auto addBox = [&](const OrientedBox& box) {
      for (const Point2& corner : box.corners()) add(corner);
    };
    for (const HeaderBound& bound : header_bounds_) add(bound.point);
    for (const Segment& wall : map_.walls) {
      add(wall.a);
      add(wall.b);
    }
    for (const Point2& point : map_.points) add(point);
    for (const NamedScan& scan : map_.scans) {
      for (const Point2& point : scan.points) add(point);
    }
    for (const BoxObstacle& box : map_.obstacles) addBox(box.footprint);
    for (const Distractor& distractor : map_.distractors) addBox(distractor.footprint);
    if (map_.green) addBox(map_.green->area);
    if (map_.yellow) addBox(map_.yellow->asBox());
    if (map_.dock) {
      for (const OrientedBox& guide : map_.dock->guides) addBox(guide);
      addBox(map_.dock->base);
    }
    if (map_.home) add({map_.home->x_mm, map_.home->y_mm});
    if (min_x > max_x) return;  // nothing in the map: bounds stay at the origin
    map_.min_pos = {min_x, min_y};
    map_.max_pos = {max_x, max_y};
  }

  std::string source_;
  LabMap map_;
  std::vector<HeaderRecord> map_infos_;
  std::vector<HeaderRecord> cairns_;
  std::map<SpeedyKind, Declaration> declarations_;
  std::map<std::string, int> header_key_lines_;
  std::vector<HeaderBound> header_bounds_;
  std::vector<ScanState> scans_;  // the default scan first, then the named ones
  int sources_line_ = 0;
  Section current_section_;
  const Section* section_ = nullptr;  // null while in the header
  std::vector<int> wall_lines_;
  std::optional<int> green_line_;
  std::optional<int> yellow_line_;
  std::optional<int> dock_line_;
};

std::string formatWhat(const std::string& file, int line, const std::string& message) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " + message : file + ": " + message;
}

}  // namespace

MapError::MapError(std::string file, int line, const std::string& message)
    : std::runtime_error(formatWhat(file, line, message)),
      file_(std::move(file)),
      line_(line),
      message_(message) {}

LabMap parseMap(std::string_view text, const std::string& source_name) {
  return MapParser(source_name).parse(text);
}

std::string readMapText(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw MapError(name, 0, "is a directory, not a map file");
  const std::string limit = "the " + std::to_string(kMaxMapFileBytes >> 20) + " MiB a map may have";
  if (std::filesystem::is_regular_file(path, error)) {
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    if (!error && size > kMaxMapFileBytes) {
      throw MapError(name, 0, "the file is " + std::to_string(size) + " bytes, more than " + limit);
    }
  }
  std::ifstream file(path, std::ios::binary);
  if (!file)
    throw MapError(name, 0, "cannot open the map file (" + std::string(std::strerror(errno)) + ")");

  // The first line, checked before the rest is read: a file that is not a map (or /dev/zero)
  // fails after one line's worth of bytes.
  std::string text(kMaxMapLineChars + 2, '\0');
  file.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(file.gcount()));
  if (file.bad()) throw MapError(name, 0, "cannot read the map file");
  const std::size_t first_end = text.find_first_of("\r\n");
  if (first_end == std::string::npos && text.size() > kMaxMapLineChars) {
    throw MapError(name, 1,
                   "the line is longer than " + std::to_string(kMaxMapLineChars) +
                       " characters (ARIA's reader cuts longer lines)");
  }
  if (!text.empty()) {
    mapCategory(std::string_view(text).substr(0, first_end), name);
  }

  std::array<char, 1 << 16> chunk{};
  while (file) {
    file.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto got = static_cast<std::size_t>(file.gcount());
    if (text.size() + got > kMaxMapFileBytes) {
      throw MapError(name, 0, "the file holds more than " + limit);
    }
    text.append(chunk.data(), got);
  }
  if (file.bad()) throw MapError(name, 0, "cannot read the map file");
  return text;
}

LabMap loadMap(const std::filesystem::path& path) {
  return parseMap(readMapText(path), path.string());
}

}  // namespace speedy::world
