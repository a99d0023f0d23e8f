// Bad input meets a one-line error that says where and what, a non-zero exit status, and no output
// file (nor a temporary) left behind; a malformed command line exits with 2.
#include <doctest/doctest.h>

#include <cstdlib>
#include <string>

#include "cli_support.hpp"

using namespace hallucinate::cli_test;

namespace {

std::string scan_line(int beams, double range = 4.0) {
  std::string l;
  for (int k = 0; k < beams; ++k) l += (k ? " " : "") + std::to_string(range);
  return l + "\n";
}

// Runs a failing command writing to DIR/out.txt and DIR/pictures.svg; checks the contract.
void expect_failure(const std::string& args, const std::string& dir, int status, const std::string& says) {
  const Run r = run("--weights '" + golden_weights("authors_add_g2") + "' --output '" + dir + "/out.txt' --svg '" +
                        dir + "/pictures.svg' " + args,
                    dir);
  CAPTURE(args);
  CAPTURE(r.err);
  CHECK(r.status == status);
  CHECK(r.out.empty());
  CHECK(r.err.rfind("hallucinate: ", 0) == 0);
  CHECK(r.err.find(says) != std::string::npos);
  if (status == 1) CHECK(lines_of(r.err) == 1);
  for (const std::string& f : listing(dir)) CHECK_MESSAGE(f.rfind("in", 0) == 0, "left behind: " << f);
}

}  // namespace

TEST_CASE("a line with the wrong number of beams: its line number and both counts") {
  const std::string dir = scratch("wrong_count");
  spit(dir + "/in.txt", scan_line(126) + "# a comment line\n" + scan_line(125));
  expect_failure("'" + dir + "/in.txt'", dir, 1, "line 3: 125 ranges, but the first scan has 126");
}

TEST_CASE("a HALLUCINATE_ISA the network would ignore is refused in one line, not silently run past") {
  const std::string dir = scratch("isa");
  spit(dir + "/in.txt", scan_line(126));
  ::setenv("HALLUCINATE_ISA", "avx1024", 1);
  expect_failure("'" + dir + "/in.txt'", dir, 1, "HALLUCINATE_ISA");
  ::unsetenv("HALLUCINATE_ISA");
  const Run ok = run("--weights '" + golden_weights("authors_add_g2") + "' '" + dir + "/in.txt'", dir);
  CHECK(ok.status == 0);  // the control: the same command without it runs
}

TEST_CASE("an unparsable value: line and column") {
  const std::string dir = scratch("bad_value");
  std::string second = scan_line(126);
  second.replace(0, 8, "4.0 4.Xm");  // the second token starts at column 5
  spit(dir + "/in.txt", scan_line(126) + second);
  expect_failure("'" + dir + "/in.txt'", dir, 1, "line 2, column 5: range '4.Xm' is not a number");
}

TEST_CASE("an unreadable input file") {
  const std::string dir = scratch("unreadable");
  expect_failure("'" + dir + "/in_missing.txt'", dir, 1, "cannot read '" + dir + "/in_missing.txt': No such file");
  expect_failure("'" + dir + "'", dir, 1, "Is a directory");
}

TEST_CASE("weights that do not fit") {
  const std::string dir = scratch("weights");
  spit(dir + "/in.txt", scan_line(128));
  // The file says 126 beams; asking for the paper's 128 contradicts it.
  expect_failure("--beams 128 '" + dir + "/in.txt'", dir, 1, "metadata 'beams' is 126 but this network's spec has 128");
  // Not a safetensors file at all, and a missing one.
  spit(dir + "/in_weights.safetensors", "this is not a weights file");
  const Run r = run("--weights '" + dir + "/in_weights.safetensors' --output '" + dir + "/out.txt' '" + dir + "/in.txt'", dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("weights '" + dir + "/in_weights.safetensors'") != std::string::npos);
  CHECK(lines_of(r.err) == 1);
  CHECK_FALSE(exists(dir + "/out.txt"));
  const Run missing = run("--weights '" + dir + "/nothing.safetensors' '" + dir + "/in.txt'", dir);
  CHECK(missing.status == 1);
  CHECK(missing.err.find("cannot read weights '" + dir + "/nothing.safetensors'") != std::string::npos);
}

TEST_CASE("fewer beams than one window, a field of view that contradicts the beam count") {
  const std::string dir = scratch("geometry");
  spit(dir + "/in.txt", scan_line(100));
  expect_failure("'" + dir + "/in.txt'", dir, 1, "fewer than one window of 126");
  spit(dir + "/in.txt", scan_line(200));
  expect_failure("--fov 270 --resolution 0.5 '" + dir + "/in.txt'", dir, 1, "is 540 beams, but the scans have 200");
}

TEST_CASE("broken npy and CARMEN inputs") {
  const std::string dir = scratch("formats");
  const std::string dict = "{'descr': '<i4', 'fortran_order': False, 'shape': (1, 126), }\n";
  spit(dir + "/in.npy", std::string("\x93NUMPY\x01\x00", 8) + char(dict.size()) + char(0) + dict +
                            std::string(126 * 4, '\0'));
  expect_failure("'" + dir + "/in.npy'", dir, 1, "dtype '<i4' is not supported");
  spit(dir + "/in.log", "PARAM robot_name test\nFLASER 181 1.0 2.0\n");
  expect_failure("'" + dir + "/in.log'", dir, 1, "line 2, column");
  spit(dir + "/in.txt", "");
  expect_failure("'" + dir + "/in.txt'", dir, 1, "no scans");
}

TEST_CASE("a failure after the output exists already leaves the old file as it was") {
  const std::string dir = scratch("keeps_old");
  spit(dir + "/in_old.txt", "old contents\n");
  spit(dir + "/in.txt", scan_line(126) + scan_line(3));
  const Run r = run("--weights '" + golden_weights("authors_add_g2") + "' --output '" + dir + "/in_old.txt' '" + dir +
                        "/in.txt'",
                    dir);
  CHECK(r.status == 1);
  CHECK(slurp(dir + "/in_old.txt") == "old contents\n");
  CHECK(listing(dir).size() == 2);
}

TEST_CASE("an output in a folder that does not exist") {
  const std::string dir = scratch("no_folder");
  spit(dir + "/in.txt", scan_line(126));
  const Run r = run("--weights '" + golden_weights("authors_add_g2") + "' --output '" + dir + "/no/out.txt' '" + dir +
                        "/in.txt'",
                    dir);
  CHECK(r.status == 1);
  CHECK(r.err.find("cannot write '" + dir + "/no/out.txt'") != std::string::npos);
}

TEST_CASE("command-line mistakes exit with 2 and the usage") {
  const std::string dir = scratch("usage");
  for (const char* args : {"--mode fast", "--format csv", "--beams 100", "--gamma 3", "--skip some", "--fov -5",
                           "--resolution", "--frobnicate", "a.txt b.txt"}) {
    CAPTURE(args);
    const Run r = run(args, dir);
    CHECK(r.status == 2);
    CHECK(r.err.find("usage: hallucinate") != std::string::npos);
  }
  const Run help = run("--help", dir);
  CHECK(help.status == 0);
  CHECK(help.out.find("usage: hallucinate") != std::string::npos);
}
