// How the tool replaces its output (util/safe_write.hpp): never through a
// link or over a file planted under a temporary name, nothing left behind
// when interrupted or failing, the existing output's mode kept.
#include <fcntl.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <poll.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_run.hpp"

namespace cli_test {
namespace {

// A folder of its own for each test, so that its listing is the test's alone.
fs::path fresh_folder(const std::string& name) {
  const fs::path d = scratch() / ("safe-writes-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::set<std::string> listing(const fs::path& d) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(d)) names.insert(e.path().filename().string());
  return names;
}

std::string normals_f32(std::size_t n) {
  std::string s(n * 12, '\0');
  const float z = 1.0f;
  for (std::size_t i = 0; i < n; ++i) std::memcpy(&s[i * 12 + 8], &z, 4);
  return s;
}

// `normpack ARGS` as a child of this process, held before exec until
// `before_exec(pid)` has run, so that names made from its pid can be planted
// first. `in_child` runs in the child just before exec (limits, dispositions).
struct Child {
  pid_t pid = -1;
  int gate = -1;
};

Child start(const std::vector<std::string>& args, const fs::path& log, void (*in_child)() = nullptr) {
  int fds[2];
  if (::pipe(fds) != 0) ADD_FAILURE() << "pipe: " << std::strerror(errno);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[1]);
    char c;
    while (::read(fds[0], &c, 1) < 0 && errno == EINTR) {
    }
    ::close(fds[0]);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    if (in_child) in_child();
    const int err = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (err >= 0) ::dup2(err, 2);
    const std::string cli = normpack_test::cli_path();
    std::vector<char*> argv{const_cast<char*>(cli.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(cli.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[0]);
  return {pid, fds[1]};
}

void release(Child& c) {
  if (::write(c.gate, "x", 1) != 1) ADD_FAILURE() << "cannot release the child";
  ::close(c.gate);
}

int wait_for(const Child& c) {
  int status = 0;
  while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

// Every temporary name the old writer could have used for OUT in a run of
// pid `pid` (OUT.tmp-<pid>, for the pid and its neighbours, in case the tool
// ever runs through a wrapper), and fixed names a writer might pick.
std::vector<fs::path> guessable_temp_names(const fs::path& out, pid_t pid) {
  std::vector<fs::path> names;
  for (pid_t p = pid - 20; p <= pid + 20; ++p)
    if (p > 0) names.push_back(out.string() + ".tmp-" + std::to_string(p));
  for (const char* suffix : {".tmp", ".tmp-", ".tmp-0", "~", ".new", ".part", ".swp"})
    names.push_back(out.string() + suffix);
  names.push_back(out.parent_path() / ("." + out.filename().string() + ".tmp"));
  return names;
}

const std::vector<std::string> kOutputs = {"out.npk", "out.u32"};

TEST(CliSafeWrites, PlantedSymlinksUnderTempNamesAreNotFollowed) {
  for (const std::string& name : kOutputs) {
    const fs::path d = fresh_folder("symlinks");
    spit(d / "in.f32", normals_f32(100));
    const fs::path victim = d / "victim";
    spit(victim, "precious");
    Child c = start({"encode", (d / "in.f32").string(), "-o", (d / name).string(), "-q", "--method", "subdivision",
                     "--base", "covering-17", "--bits", "16"},
                    d / "stderr");
    const std::vector<fs::path> planted = guessable_temp_names(d / name, c.pid);
    for (const fs::path& p : planted) fs::create_symlink(victim, p);
    release(c);
    const int status = wait_for(c);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << name << ": " << describe(status) << "\n"
                                                              << slurp(d / "stderr");
    EXPECT_TRUE(slurp(victim) == "precious") << name << ": a planted link was written through";
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(d / name))) << name << " is not a plain file";
    EXPECT_GT(fs::file_size(d / name), 0u) << name;
    for (const fs::path& p : planted) {
      EXPECT_TRUE(fs::is_symlink(fs::symlink_status(p))) << p << " was replaced or removed";
    }
  }
}

TEST(CliSafeWrites, PlantedFilesUnderTempNamesAreNotClobbered) {
  for (const std::string& name : kOutputs) {
    const fs::path d = fresh_folder("files");
    spit(d / "in.f32", normals_f32(100));
    Child c = start({"encode", (d / "in.f32").string(), "-o", (d / name).string(), "-q", "--method", "subdivision",
                     "--base", "covering-17", "--bits", "16"},
                    d / "stderr");
    const std::vector<fs::path> planted = guessable_temp_names(d / name, c.pid);
    for (const fs::path& p : planted) spit(p, "planted " + p.filename().string());
    release(c);
    const int status = wait_for(c);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << name << ": " << describe(status) << "\n"
                                                              << slurp(d / "stderr");
    for (const fs::path& p : planted) EXPECT_EQ(slurp(p), "planted " + p.filename().string()) << p;
    EXPECT_GT(fs::file_size(d / name), 0u);
    EXPECT_NE(slurp(d / name).substr(0, 7), "planted") << name << " is a planted file renamed into place";
  }
}

// The documented choice (--force's help): a link at the output's own name is
// replaced by the file, as mv does; its target is left alone.
TEST(CliSafeWrites, OutputSymlinkIsReplacedAndItsTargetLeftAlone) {
  const fs::path d = fresh_folder("output-link");
  spit(d / "in.f32", normals_f32(10));
  spit(d / "target", "precious");
  fs::create_symlink(d / "target", d / "out.npk");
  const CliRun r = run("encode " + q(d / "in.f32") + " -o " + q(d / "out.npk") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(d / "target"), "precious");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(d / "out.npk")));
  EXPECT_EQ(listing(d), (std::set<std::string>{"in.f32", "out.npk", "target"}));
}

TEST(CliSafeWrites, AnExistingOutputKeepsItsMode) {
  const fs::path d = fresh_folder("mode");
  spit(d / "in.f32", normals_f32(10));
  const mode_t old_mask = ::umask(022);
  for (const std::string& name : {"out.npk", "out.u32"}) {
    spit(d / name, "old");
    ASSERT_EQ(::chmod((d / name).c_str(), 0600), 0);
    const CliRun r = run("encode " + q(d / "in.f32") + " -o " + q(d / name) + " -q " + kCodec);
    ASSERT_EQ(r.code, 0) << r.err;
    struct stat st {};
    ASSERT_EQ(::stat((d / name).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600u) << name;
    EXPECT_NE(slurp(d / name), "old");
  }
  // A new file: 0666 less the umask.
  ::umask(027);
  const CliRun r = run("encode " + q(d / "in.f32") + " -o " + q(d / "new.npk") + " -q");
  ::umask(old_mask);
  ASSERT_EQ(r.code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::stat((d / "new.npk").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
}

// A failed write (here: past the file-size limit) is exit 4, leaves the old
// output as it was and no temporary file.
TEST(CliSafeWrites, AFailedWriteLeavesNothingBehind) {
  const fs::path d = fresh_folder("failed");
  spit(d / "in.f32", normals_f32(10000));
  spit(d / "out.u32", "old");
  Child c = start({"encode", (d / "in.f32").string(), "-o", (d / "out.u32").string(), "-q", "--method", "subdivision",
                   "--base", "covering-17", "--bits", "16"},
                  d / "stderr", [] {
                    ::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
                    const rlimit lim{20000, 20000};
                    ::setrlimit(RLIMIT_FSIZE, &lim);
                  });
  release(c);
  const int status = wait_for(c);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 4) << describe(status) << "\n" << slurp(d / "stderr");
  EXPECT_NE(slurp(d / "stderr").find("out.u32"), std::string::npos) << slurp(d / "stderr");
  EXPECT_EQ(slurp(d / "out.u32"), "old");
  EXPECT_EQ(listing(d), (std::set<std::string>{"in.f32", "out.u32", "stderr"}));
}

// Durable as well as atomic: the temporary file is fsync'd before the rename
// and the folder after it, as strace sees the system calls.
TEST(CliSafeWrites, FsyncsTheFileBeforeTheRenameAndTheFolderAfter) {
  if (std::system("strace -V >/dev/null 2>&1") != 0) GTEST_SKIP() << "strace is not installed";
  const fs::path d = fresh_folder("fsync");
  spit(d / "in.f32", normals_f32(10));
  const fs::path trace = d / "trace";
  const int rc = std::system(("strace -qq -o " + q(trace) + " -e trace=openat,fsync,fdatasync,rename,renameat,"
                              "renameat2,close '" + normpack_test::cli_path() + "' encode " + q(d / "in.f32") +
                              " -o " + q(d / "out.npk") + " -q 2>/dev/null")
                                 .c_str());
  if (!fs::exists(trace) || fs::file_size(trace) == 0) GTEST_SKIP() << "strace cannot trace here";
  ASSERT_EQ(rc, 0);
  // Each line: the call, by its fd or the names it takes.
  std::istringstream lines(slurp(trace));
  std::string line, tmp_fd, dir_fd;
  enum { opened, synced, renamed, dir_opened, dir_synced } step{};
  bool have = false;
  const std::string out = (d / "out.npk").string(), tmp_prefix = out + ".tmp-";
  while (std::getline(lines, line)) {
    const std::size_t eq = line.rfind(" = ");
    const std::string ret = eq == std::string::npos ? "" : line.substr(eq + 3);
    if (!have && line.starts_with("openat(") && line.find(tmp_prefix) != std::string::npos) {
      EXPECT_NE(line.find("O_EXCL"), std::string::npos) << line;
      EXPECT_NE(line.find("O_NOFOLLOW"), std::string::npos) << line;
      tmp_fd = ret;
      have = true;
      step = opened;
    } else if (have && step == opened && (line.starts_with("fsync(" + tmp_fd + ")") ||
                                          line.starts_with("fdatasync(" + tmp_fd + ")"))) {
      step = synced;
    } else if (have && line.starts_with("rename") && line.find(tmp_prefix) != std::string::npos) {
      EXPECT_EQ(step, synced) << "renamed before the file was fsync'd: " << line;
      EXPECT_NE(line.find("\"" + out + "\""), std::string::npos) << line;
      step = renamed;
    } else if (have && step == renamed && line.starts_with("openat(") && line.find("O_DIRECTORY") != std::string::npos &&
               line.find("\"" + d.string() + "\"") != std::string::npos) {
      dir_fd = ret;
      step = dir_opened;
    } else if (have && step == dir_opened && line.starts_with("fsync(" + dir_fd + ")")) {
      step = dir_synced;
    }
  }
  ASSERT_TRUE(have) << "no temporary file opened beside " << out << ":\n" << slurp(trace);
  EXPECT_EQ(step, dir_synced) << "the folder was not fsync'd after the rename:\n" << slurp(trace);
}

// SIGINT or SIGTERM while the output is being written: the temporary file is
// removed, the old output is untouched, and the tool dies of the signal.
class CliSignalMidWrite : public ::testing::TestWithParam<int> {};

TEST_P(CliSignalMidWrite, LeavesNoTempFileAndTheOldOutput) {
  const int sig = GetParam();
  const fs::path d = fresh_folder(std::string("signal-") + std::to_string(sig));
  // 8 M codes (32 MB) decode to 96 MB of normals: a write long enough to hit.
  spit(d / "in.u32", std::string(std::size_t{32} << 20, '\0'));
  int killed = 0;
  for (int attempt = 0; attempt < 5 && killed == 0; ++attempt) {
    spit(d / "out.f32", "old");
    const int in = ::inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
    ASSERT_GE(in, 0);
    ASSERT_GE(::inotify_add_watch(in, d.c_str(), IN_CREATE), 0);
    Child c = start({"decode", (d / "in.u32").string(), "-o", (d / "out.f32").string(), "-q", "--method",
                     "subdivision", "--base", "covering-17", "--bits", "16"},
                    d / "stderr");
    release(c);
    bool sent = false;
    int status = 0;
    while (!sent) {
      if (::waitpid(c.pid, &status, WNOHANG) == c.pid) break;
      pollfd p{in, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      alignas(inotify_event) char buf[4096];
      const ssize_t n = ::read(in, buf, sizeof buf);
      for (ssize_t at = 0; at < n;) {
        const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
        const std::string made = e->len ? e->name : "";
        if (made != "out.f32" && made != "stderr" && !sent) {
          ::kill(c.pid, sig);
          sent = true;
        }
        at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
      }
    }
    if (sent) status = wait_for(c);
    ::close(in);
    std::set<std::string> names = listing(d);
    EXPECT_EQ(names, (std::set<std::string>{"in.u32", "out.f32", "stderr"})) << describe(status);
    if (WIFSIGNALED(status)) {
      EXPECT_EQ(WTERMSIG(status), sig);
      EXPECT_EQ(slurp(d / "out.f32"), "old") << "the output was replaced although the tool was killed";
      ++killed;
    } else {
      // Finished before the signal: then the output is whole.
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << describe(status) << slurp(d / "stderr");
      EXPECT_EQ(fs::file_size(d / "out.f32"), std::size_t{96} << 20);
    }
  }
  EXPECT_EQ(killed, 1) << "never caught the tool in the middle of its write";
}

INSTANTIATE_TEST_SUITE_P(Signals, CliSignalMidWrite, ::testing::Values(SIGINT, SIGTERM),
                         [](const auto& info) { return std::string(sigabbrev_np(info.param)); });

}  // namespace
}  // namespace cli_test
