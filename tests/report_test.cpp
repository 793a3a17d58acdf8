// oops plot and oops report: the PNG charts (gnuplot), the self-contained HTML page, its trace
// excerpts, and the page as headless Chromium (Debian's chromium) loads and draws it.
#include "run/commands/report.hpp"

#include <gtest/gtest.h>
#include <png.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "domains/registry.hpp"

namespace oops {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("oops-report-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string q(const std::string& s) { return "'" + s + "'"; }

// Runs a shell command line; returns its exit code (128 + signal if killed).
int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Runs oops with `args`, stdout to `out` (if given); returns the exit code.
int oops(const std::string& args, const std::string& out = "/dev/null") {
  return sh("timeout 120 '" + std::string(OOPS_BINARY) + "' " + args + " </dev/null >" + q(out) +
            " 2>&1");
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// What a PNG shows, roughly: enough to tell a chart or a page from an empty canvas.
struct Picture {
  bool ok = false;
  unsigned width = 0, height = 0;
  double inked = 0;    // fraction of pixels that are not (nearly) white
  size_t colours = 0;  // distinct colours (counted up to 10000)
  std::vector<png_byte> rgb;

  // Pixels of this colour (0xRRGGBB, each channel within 24: lines are antialiased) right of
  // x = left * width. A chart draws each series in its own colour; its legend (top left) has the
  // colour too, the right half only if data does.
  size_t pixels_of(uint32_t colour, double left = 0) const {
    size_t n = 0;
    const int want[3] = {static_cast<int>(colour >> 16), static_cast<int>(colour >> 8 & 255),
                         static_cast<int>(colour & 255)};
    for (size_t k = 0; k + 2 < rgb.size(); k += 3) {
      bool near = static_cast<double>((k / 3) % width) >= left * static_cast<double>(width);
      for (int c = 0; c < 3 && near; ++c) near = std::abs(rgb[k + c] - want[c]) <= 24;
      n += near;
    }
    return n;
  }
};

Picture read_png(const std::string& path) {
  Picture p;
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return p;
  img.format = PNG_FORMAT_RGB;
  std::vector<png_byte> px(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, px.data(), 0, nullptr)) {
    png_image_free(&img);
    return p;
  }
  std::set<uint32_t> colours;
  size_t inked = 0;
  for (size_t k = 0; k + 2 < px.size(); k += 3) {
    inked += px[k] < 235 || px[k + 1] < 235 || px[k + 2] < 235;
    if (colours.size() < 10000) colours.insert(px[k] << 16 | px[k + 1] << 8 | px[k + 2]);
  }
  p.ok = true;
  p.width = img.width;
  p.height = img.height;
  p.inked = static_cast<double>(inked) / static_cast<double>(img.width * img.height);
  p.colours = colours.size();
  p.rgb = std::move(px);
  return p;
}

// An experiment whose name needs escaping in HTML and in gnuplot: the symmetry tasks.
const char* kOddName = "it's <b>&</b>";

// The first solved 1^n2^n tasks (well under a second; task 4 is the first fresh program after
// task 1, so the search chart has both kinds of point), made once.
constexpr size_t kRunTasks = 4;
const std::string& symmetry_run() {
  static const std::string dir = [] {
    const std::string d = scratch("symmetry");
    std::string toml = slurp(std::string(OOPS_SOURCE_DIR) + "/experiments/symmetry.toml");
    toml = std::regex_replace(toml, std::regex("\nname = \"symmetry\""),
                              std::string("\nname = \"") + kOddName + "\"");
    toml += std::string("\n[[paper]]\nfact = \"") + kOddName +
            "\"\nsource = \"<i>a</i> paper\"\ntask = 1\nsearch = \"fresh\"\n";
    write(d + "/odd.toml", toml);
    EXPECT_EQ(oops("run " + q(d + "/odd.toml") + " --tasks " + std::to_string(kRunTasks) +
                   " -q --out " + q(d + "/run")),
              0);
    return d + "/run";
  }();
  return dir;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

TEST(Plot, DrawsTheRunsCharts) {
  const std::string d = symmetry_run();
  const std::string listing = scratch("plot-listing") + "/out.txt";
  ASSERT_EQ(oops("plot " + q(d), listing), 0) << slurp(listing);
  EXPECT_EQ(lines_of(slurp(listing)),
            (std::vector<std::string>{d + "/plots/search.png", d + "/plots/time.png"}));
  // each chart shows its series, in the colours plots.gp gives them
  const std::vector<std::pair<std::string, std::vector<uint32_t>>> charts = {
      {"search.png", {0x1f77b4 /* T */, 0xff7f0e /* programs tested */}},
      {"time.png", {0x2ca02c /* time units */, 0x9467bd /* wall seconds */}}};
  for (const auto& [name, series] : charts) {
    const Picture p = read_png(d + "/plots/" + name);
    ASSERT_TRUE(p.ok) << name;
    EXPECT_EQ(p.width, 900u);
    EXPECT_EQ(p.height, 480u);
    EXPECT_GT(p.inked, 0.01) << name << " is nearly blank";
    for (uint32_t c : series)
      EXPECT_GT(p.pixels_of(c, 0.5), 15u) << name << ": no data drawn in #" << std::hex << c;
  }
  // 1^n2^n has no distances or counts to plot
  EXPECT_FALSE(fs::exists(d + "/plots/distance.png"));
  EXPECT_FALSE(fs::exists(d + "/plots/results.png"));
  // the data gnuplot drew: one row per task, T as in summary.json
  const nlohmann::json summary = nlohmann::json::parse(slurp(d + "/summary.json"));
  std::vector<std::string> rows = lines_of(slurp(d + "/plots/tasks.tsv"));
  ASSERT_EQ(rows.size(), kRunTasks + 1);  // a header and the tasks
  for (size_t k = 0; k < kRunTasks; ++k) {
    std::istringstream row(rows[k + 1]);
    int64_t index = 0, T = 0;
    row >> index >> T;
    EXPECT_EQ(index, summary["tasks"][k]["index"].get<int64_t>());
    EXPECT_EQ(T, summary["tasks"][k]["T"].get<int64_t>());
  }
  EXPECT_FALSE(fs::exists(d + "/.plots-drawing-" + std::to_string(::getpid())));
}

// a summary.json as a domain with results writes it; the plot reads nothing else
std::string summary_with(const std::vector<nlohmann::json>& results) {
  nlohmann::json tasks = nlohmann::json::array();
  int64_t k = 1, T = 1 << 16;
  for (const nlohmann::json& r : results) {
    nlohmann::json t = {{"index", k},
                        {"name", "task " + std::to_string(k)},
                        {"solved", k != 2},
                        {"T", T},
                        {"search", k == 2 ? nlohmann::json(nullptr)
                                          : nlohmann::json(k == 1 ? "fresh" : "prolongation")},
                        {"start", 34},
                        {"program", "c1"},
                        {"new_tokens", "c1"},
                        {"tests", 100 * k},
                        {"try_calls", 100 * k},
                        {"instructions", 1000 * k},
                        {"time_units", 5000 * k},
                        {"wall_s", 0.5 * static_cast<double>(k)}};
    t.update(r);
    tasks.push_back(t);
    ++k;
    T *= 4;
  }
  return nlohmann::json({{"experiment", {{"name", "hand-made"}}}, {"tasks", tasks}}).dump();
}

TEST(Plot, DistancesOrTheDomainsOwnResults) {
  // distances (keys ending in _m) get a chart of their own, in metres
  std::string d = scratch("plot-distance");
  write(d + "/summary.json",
        summary_with({{{"required_m", 2.0}, {"reached_m", 2.4}, {"applyforces", 2}},
                      {{"required_m", 6.8}, {"reached_m", 3.1}, {"applyforces", 9}},
                      {{"required_m", 6.8}, {"reached_m", 12.5}, {"applyforces", 40}}}));
  ASSERT_EQ(oops("plot " + q(d)), 0);
  Picture p = read_png(d + "/plots/distance.png");
  ASSERT_TRUE(p.ok);
  EXPECT_GT(p.pixels_of(0x1f77b4, 0.5), 15u) << "reached_m";
  EXPECT_GT(p.pixels_of(0xd62728, 0.5), 15u) << "required_m";
  EXPECT_FALSE(fs::exists(d + "/plots/results.png"));
  const std::string gp = slurp(d + "/plots/plots.gp");
  EXPECT_NE(gp.find("'reached (m)'"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("applyforces"), std::string::npos) << "counts are not drawn beside distances";
  EXPECT_NE(gp.find("given up"), std::string::npos) << "task 2 was given up";
  // other numeric results (Hanoi's moves) get a chart of the domain's results
  d = scratch("plot-results");
  write(d + "/summary.json", summary_with({{{"moves", 1}}, {{"moves", 3}}, {{"moves", 7}}}));
  ASSERT_EQ(oops("plot " + q(d)), 0);
  p = read_png(d + "/plots/results.png");
  ASSERT_TRUE(p.ok);
  EXPECT_GT(p.pixels_of(0x1f77b4, 0.5), 15u) << "moves";
  EXPECT_FALSE(fs::exists(d + "/plots/distance.png"));
}

TEST(Report, TraceExcerptIsTheHeadAndTailOfExecsTrace) {
  const Experiment x = load_experiment("symmetry");
  const TraceExcerpt e = trace_excerpt(x, {"defnp c1 calltp c2 endnp"}, 0, 1, 100000, 5, 3);
  EXPECT_EQ(e.lines, 51u);  // one line per instruction; 1^n2^n has no notes
  EXPECT_EQ(e.steps, 51u);
  EXPECT_EQ(e.outcome, "solved");
  EXPECT_EQ(e.time_units, 103);
  EXPECT_EQ(e.start, 34);
  const std::string out = scratch("trace") + "/trace.txt";
  ASSERT_EQ(oops("exec -e symmetry -n 1 --trace 'defnp c1 calltp c2 endnp'", out), 0);
  const std::vector<std::string> all = lines_of(slurp(out));
  ASSERT_GE(all.size(), 52u);
  const std::vector<std::string> rows(all.begin() + 1, all.begin() + 52);  // after the header
  EXPECT_EQ(e.head, std::vector<std::string>(rows.begin(), rows.begin() + 5));
  EXPECT_EQ(e.tail, std::vector<std::string>(rows.end() - 3, rows.end()));
}

// the report of the symmetry run with a filmstrip for task 1, made once
const std::string& symmetry_report() {
  static const std::string page = [] {
    const std::string d = symmetry_run();
    EXPECT_EQ(oops("plot " + q(d)), 0);
    fs::create_directories(d + "/render");
    fs::copy_file(d + "/plots/time.png", d + "/render/task-1.png",
                  fs::copy_options::overwrite_existing);
    EXPECT_EQ(oops("report " + q(d)), 0);
    return d + "/report.html";
  }();
  return page;
}

TEST(Report, PageIsSelfContainedAndComplete) {
  const std::string html = slurp(symmetry_report());
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(count(html, "<tr class=\"task"), kRunTasks);
  EXPECT_EQ(count(html, "<img "), 3u);  // two plots and task 1's filmstrip
  EXPECT_EQ(count(html, "src=\"data:image/png;base64,"), 3u);
  // nothing outside the page
  EXPECT_EQ(count(html, "src=\""), count(html, "src=\"data:"));
  for (const char* outside : {"http:", "https:", "<link", "<script", "url(", "file:"})
    EXPECT_EQ(html.find(outside), std::string::npos) << outside;
  // the experiment's name, escaped
  EXPECT_NE(html.find("it&#39;s &lt;b&gt;&amp;&lt;/b&gt;"), std::string::npos);
  EXPECT_EQ(html.find(kOddName), std::string::npos);
  // each task: its program with the added tokens marked, a trace that replays to a solution
  EXPECT_EQ(count(html, "<section class=\"task\""), kRunTasks);
  EXPECT_GE(count(html, "<mark>"), 2u);
  EXPECT_EQ(count(html, "IP   OC  INSTRUCTION"), kRunTasks);
  EXPECT_EQ(count(html, "solved after"), kRunTasks);
  EXPECT_EQ(html.find("The replay began at"), std::string::npos)
      << "a replay started elsewhere than the run";
  // the paper beside the run: one row per [[paper]] fact (symmetry.toml's and the odd one), each
  // with its verdict, escaped like the rest
  const size_t paper = html.find("<h2>Paper and this run</h2>");
  ASSERT_NE(paper, std::string::npos);
  EXPECT_LT(html.find("<table id=\"summary\">"), paper);
  const std::string section = html.substr(paper, html.find("<h2>Plots</h2>") - paper);
  const size_t facts = count(section, "<tr class=\"fact ");
  EXPECT_GE(facts, 2u);
  EXPECT_EQ(count(section, "<td class=\"text verdict\">"), facts);
  EXPECT_NE(
      section.find(
          "<tr class=\"fact reproduced\"><td class=\"text\">it&#39;s &lt;b&gt;&amp;&lt;/b&gt;</td>"
          "<td class=\"text\">&lt;i&gt;a&lt;/i&gt; paper</td>"),
      std::string::npos)
      << section;
  EXPECT_NE(section.find("<tr class=\"fact not-reached\">"), std::string::npos)
      << "a 4-task run does not reach task 30";
  EXPECT_NE(section.find("<span class=\"differs\">"), std::string::npos)
      << "the checks that differ are marked";
  // task 1's filmstrip sits in task 1's section
  const size_t t1 = html.find("id=\"task-1\""), t2 = html.find("id=\"task-2\""),
               strip = html.find("render/task-1.png");
  EXPECT_TRUE(t1 < strip && strip < t2);
}

TEST(Report, VideosAndOtherPicturesAreEmbedded) {
  const std::string d = scratch("video") + "/run";
  fs::copy(symmetry_run(), d, fs::copy_options::recursive);
  ASSERT_EQ(oops("plot " + q(d)), 0);
  fs::create_directories(d + "/render");
  write(d + "/render/task-2.mp4", std::string("\0\0\0\x18"
                                              "ftypmp42",
                                              12));
  fs::copy_file(d + "/plots/search.png", d + "/render/overview.png",
                fs::copy_options::overwrite_existing);
  const std::string out = d + "/elsewhere.html";
  const std::string listing = d + "/../report.txt";
  ASSERT_EQ(oops("report " + q(d) + " --out " + q(out), listing), 0) << slurp(listing);
  const std::string html = slurp(out);
  EXPECT_EQ(count(html, "<video "), 1u);
  EXPECT_EQ(count(html, "src=\"data:video/mp4;base64,AAAAGGZ0eXBtcDQy\""), 1u);
  EXPECT_LT(html.find("id=\"task-2\""), html.find("data:video/mp4"));
  EXPECT_NE(html.find("Other pictures"), std::string::npos);
  EXPECT_NE(html.find("render/overview.png"), std::string::npos);
}

TEST(Report, SnakeRunShowsDistancesNotesAndHowToRender) {
  // the snake's first task (walk 2 m) takes a fraction of a second
  const std::string d = scratch("snake") + "/run";
  ASSERT_EQ(oops("run snake --tasks 1 -q --out " + q(d)), 0);
  ASSERT_EQ(oops("report " + q(d)), 0);
  const std::string html = slurp(d + "/report.html");
  EXPECT_NE(html.find("required_m"), std::string::npos);
  EXPECT_NE(html.find("reached_m"), std::string::npos);
  EXPECT_TRUE(fs::exists(d + "/plots/distance.png"));
  EXPECT_NE(html.find("alt=\"distance.png\""), std::string::npos);
  EXPECT_NE(html.find("APPLYFORCES"), std::string::npos);
  EXPECT_NE(html.find("-&gt; nose at ("), std::string::npos)
      << "the snake's note after ApplyForces";
  EXPECT_NE(html.find("oops render " + d + " --task 1"), std::string::npos)
      << "how to make the pictures";
  EXPECT_NE(html.find("solved after"), std::string::npos);
}

TEST(Report, LoadsInHeadlessChromium) {
  ASSERT_EQ(sh("command -v chromium >/dev/null"), 0)
      << "chromium is not installed (bash scripts/setup.sh installs it)";
  const std::string page = symmetry_report();
  const std::string d = scratch("chromium");
  // a copy that records, once loaded, how many of its images decoded
  std::string html = slurp(page);
  const size_t body_end = html.rfind("</body>");
  ASSERT_NE(body_end, std::string::npos);
  html.insert(
      body_end,
      "<script>window.addEventListener('load', function () { var ok = 0, bad = 0;"
      " for (var i of document.images) { if (i.complete && i.naturalWidth > 0) ok++; else bad++; }"
      " document.body.setAttribute('data-images-ok', ok); "
      "document.body.setAttribute('data-images-broken', bad); });"
      "</script>");
  write(d + "/check.html", html);
  // the window reaches past the summary, the paper's facts and the plots to the first task's
  // program; every compositor stage runs before the screenshot is drawn (without it, a loaded
  // machine once gave a screenshot whose lowest tiles, the program, were not painted yet)
  const int rc = sh(
      "timeout 90 chromium --headless --no-sandbox --disable-gpu "
      "--run-all-compositor-stages-before-draw --user-data-dir=" +
      q(d + "/profile") + " --enable-logging=stderr --v=0 --window-size=1200,2600 --screenshot=" +
      q(d + "/shot.png") + " --dump-dom " + q("file://" + d + "/check.html") + " </dev/null >" +
      q(d + "/dom.html") + " 2>" + q(d + "/chromium.log"));
  ASSERT_EQ(rc, 0) << slurp(d + "/chromium.log");
  fs::remove_all(d + "/profile");  // Chromium's profile: megabytes nobody reads
  const std::string dom = slurp(d + "/dom.html"), log = slurp(d + "/chromium.log");
  EXPECT_NE(dom.find("data-images-ok=\"3\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("data-images-broken=\"0\""), std::string::npos);
  EXPECT_EQ(count(dom, "<tr class=\"task"), kRunTasks);
  EXPECT_NE(dom.find("<table id=\"summary\">"), std::string::npos);
  // the page's own errors (console messages, failed loads), not Chromium's about the machine
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;
  EXPECT_EQ(log.find("net::ERR_"), std::string::npos) << log;
  const Picture shot = read_png(d + "/shot.png");
  ASSERT_TRUE(shot.ok) << "no screenshot";
  EXPECT_EQ(shot.width, 1200u);
  EXPECT_GT(shot.inked, 0.02) << "the screenshot is nearly blank";
  EXPECT_GT(shot.pixels_of(0xffe066), 100u) << "no marked tokens (<mark>) on the screen";
  EXPECT_GT(shot.colours, 50u);
}

}  // namespace
}  // namespace oops
