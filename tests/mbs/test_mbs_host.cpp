// mbs_host as a user runs it: the bundled scenarios, result files, and bad scenarios refused with
// one line naming file, line and key (exit 2), a failed simulation leaving no result file (exit 1).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "cli.hpp"

namespace fs = std::filesystem;
using bevelsim::test::run;

namespace {
const fs::path kSource = BEVELSIM_SOURCE_DIR;
const std::string kHost = BEVELSIM_MBS_HOST;

fs::path scratch() {
  const fs::path d = bevelsim::test::scratch_dir("bevelsim-host");
  fs::copy_file(kSource / "data/scenarios/hypoid_axle_synthetic.h5", d / "hypoid_axle_synthetic.h5",
                fs::copy_options::overwrite_existing);
  return d;
}

// The bundled 500 rpm scenario with one text replacement, written next to a copy of its diagram.
fs::path edited(const std::string& from, const std::string& to, const std::string& name) {
  std::string text = bevelsim::test::slurp(kSource / "data/scenarios/paper_drivetrain_500rpm.toml");
  const auto p = text.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  text.replace(p, from.size(), to);
  const fs::path f = scratch() / (name + ".toml");
  std::ofstream(f) << text;
  return f;
}

unsigned line_of(const fs::path& f, const std::string& needle) {
  std::ifstream in(f);
  std::string l;
  for (unsigned n = 1; std::getline(in, l); ++n)
    if (l.find(needle) != std::string::npos) return n;
  return 0;
}
}  // namespace

TEST(MbsHost, BundledScenarioRunsAndWritesResults) {
  const fs::path out = scratch() / "p500.h5";
  fs::remove(out);
  const auto r = run(kHost + " " + (kSource / "data/scenarios/paper_drivetrain_500rpm.toml").string() + " -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_NE(r.out.find("500.0"), std::string::npos) << r.out;
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "left behind: " << e.path();
  // the file opens in h5py with no custom code, where the test environment has it
  const fs::path py = "/opt/bevelsim/venv/bin/python";
  if (fs::exists(py)) {
    const auto h = run(py.string() + " -c \"import h5py,sys; f=h5py.File(sys.argv[1]); r=f['runs/000']; "
                       "print(f.attrs['format'], r['te_total'].shape[0], f['summary/te_mean'][0])\" " + out.string());
    EXPECT_EQ(h.status, 0) << h.err;
    EXPECT_NE(h.out.find("bevelsim-mbs-results"), std::string::npos) << h.out;
  }
}

TEST(MbsHost, CsvOnRequest) {
  const fs::path f = edited("format = \"hdf5\"", "format = \"csv\"\nsignals = [\"te_total\", \"pose\"]", "csv");
  const fs::path out = f.parent_path() / "csv_out.csv";
  const auto r = run(kHost + " " + f.string() + " -o " + out.string() + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = bevelsim::test::slurp(out);
  EXPECT_EQ(text.rfind("time_s,te_total_rad,V_m,H_m,G_m,alpha_rad\n", 0), 0u) << text.substr(0, 200);
  EXPECT_GT(std::count(text.begin(), text.end(), '\n'), 1000);
}

TEST(MbsHost, BadScenarios) {
  struct Case {
    std::string from, to, key, fragment, line_needle;
  };
  const std::vector<Case> cases = {
      {"gear = \"ring gear and housing\"", "gear = \"ring gear\"", "mesh.gear", "unknown body", "gear = \"ring gear\""},
      {"name = \"left wheel\"\ninertia = \"1.2 kg*m^2\"", "name = \"left wheel\"\ninertia = \"0 kg*m^2\"",
       "bodies[6].inertia", "out of range", "inertia = \"0 kg*m^2\""},
      {"name = \"left wheel\"\ninertia = \"1.2 kg*m^2\"", "name = \"left wheel\"\ninertia = \"-1.2 kg*m^2\"",
       "bodies[6].inertia", "out of range", "inertia = \"-1.2 kg*m^2\""},
      {"[[bodies]]\nname = \"input flange\"", "[[bodies]]\nname = \"spare\"\ninertia = \"1 kg*m^2\"\n[[bodies]]\nname = \"input flange\"",
       "bodies[1].name", "not connected", "name = \"spare\""},
      {"diagram = \"hypoid_axle_synthetic.h5\"", "diagram = \"missing.h5\"", "mesh.diagram", "cannot use the diagram", "missing.h5"},
      {"diagram = \"hypoid_axle_synthetic.h5\"", "diagram = \"hypoid_axle_synthetic.h5\"\nplugin = \"./libnothere.so\"",
       "mesh.plugin", "cannot load the mesh-force plugin", "libnothere"},
      {"ratio = 3.7272727272727", "ratio = 3.9", "mesh.ratio", "ratio mismatch", "ratio = 3.9"},
  };
  int k = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key + ": " + c.fragment);
    const fs::path f = edited(c.from, c.to, "bad" + std::to_string(k++));
    const fs::path out = f.parent_path() / "never.h5";
    const auto r = run(kHost + " " + f.string() + " -o " + out.string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    const std::string where = f.string() + ":" + std::to_string(line_of(f, c.line_needle)) + ":";
    EXPECT_EQ(r.err.rfind(where, 0), 0u) << "expected " << where << " in " << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(MbsHost, CheckFindsTheRatioMismatchBeforeARun) {
  const fs::path f = edited("ratio = 3.7272727272727", "ratio = 3.9", "check_ratio");
  const auto r = run(std::string(BEVELSIM_CLI) + " check " + f.string());
  EXPECT_EQ(r.status, 2) << r.err;
  const std::string where = f.string() + ":" + std::to_string(line_of(f, "ratio = 3.9")) + ":";
  EXPECT_EQ(r.err.rfind(where, 0), 0u) << r.err;
  EXPECT_NE(r.err.find("ratio mismatch"), std::string::npos) << r.err;
  const auto ok = run(std::string(BEVELSIM_CLI) + " check " + (kSource / "data/scenarios/paper_drivetrain_500rpm.toml").string());
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("diagram: 11/41 teeth"), std::string::npos) << ok.out;
}

TEST(MbsHost, FailedRunLeavesNoResultFile) {
  // unequal wheel torques on an open differential: no static equilibrium exists
  const fs::path f = edited("body = \"right wheel\"\ntype = \"torque\"\ntorque = \"600 N*m\"",
                            "body = \"right wheel\"\ntype = \"torque\"\ntorque = \"500 N*m\"", "unbalanced");
  const fs::path out = f.parent_path() / "failed.h5";
  fs::remove(out);
  const auto r = run(kHost + " " + f.string() + " -o " + out.string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("no static equilibrium"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().string().find("failed.h5.tmp"), std::string::npos);
}
