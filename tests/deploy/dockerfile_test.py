#!/usr/bin/env python3
"""deploy/Dockerfile, checked without a Docker engine: two stages on
debian:bookworm, the build stage using scripts/setup-deps, a runtime stage
with no -dev packages, a non-root user, the default bundle and a HEALTHCHECK
through `circumplex health`; and the runtime packages are enough: every
shared library the built binaries load (ldd, owner by dpkg -S) comes from a
package the runtime stage installs, one of their dependencies (apt-cache
depends --recurse, local package lists only), or the base image.

The build context: the root .dockerignore (the one file both docker and
podman read) is an allow-list that lets in what the build reads and keeps
build trees out, and no deploy/Dockerfile.dockerignore makes BuildKit filter
differently. deploy/nginx/Dockerfile builds nginx from Debian's package on
the same base.

Usage: dockerfile_test.py REPO_DIR [BINARY...]. Without binaries (or
without dpkg/apt-cache) the library check is skipped, saying so.
"""
import os
import re
import shutil
import subprocess
import sys
import unittest

REPO = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
BINARIES = sys.argv[2:]
# In every debian:bookworm image (priority required/important).
BASE_IMAGE = {"libc6", "libgcc-s1", "libstdc++6", "zlib1g", "libzstd1", "liblzma5",
              "libselinux1", "libpcre2-8-0", "libcrypt1"}


def stages(dockerfile=os.path.join("deploy", "Dockerfile")):
    """[(from-line, [instructions])] with line continuations joined."""
    with open(os.path.join(REPO, dockerfile)) as f:
        text = re.sub(r"\\\n", " ", f.read())
    result = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.upper().startswith("FROM "):
            result.append((line, []))
        else:
            result[-1][1].append(line)
    return result


def apt_installs(instructions):
    pkgs = []
    for ins in instructions:
        for m in re.finditer(r"apt-get install ([^&;]*)", ins):
            pkgs += [w for w in m.group(1).split() if not w.startswith("-")]
    return pkgs


def ignore_patterns():
    """The root .dockerignore as [(excluding?, compiled pattern)]."""
    patterns = []
    with open(os.path.join(REPO, ".dockerignore")) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            keep = line.startswith("!")
            glob = line.lstrip("!").strip("/")
            regex = ""
            i = 0
            while i < len(glob):
                if glob.startswith("**/", i):
                    regex += "(.*/)?"
                    i += 3
                elif glob.startswith("**", i):
                    regex += ".*"
                    i += 2
                elif glob[i] == "*":
                    regex += "[^/]*"
                    i += 1
                elif glob[i] == "?":
                    regex += "[^/]"
                    i += 1
                else:
                    regex += re.escape(glob[i])
                    i += 1
            patterns.append((not keep, re.compile(regex + "$")))
    return patterns


def in_context(path, patterns):
    """Whether the engines send PATH (relative to the root): the last
    pattern matching it or one of its parent folders decides."""
    parts = path.split("/")
    prefixes = ["/".join(parts[:n]) for n in range(1, len(parts) + 1)]
    excluded = False
    for excluding, regex in patterns:
        if any(regex.match(p) for p in prefixes):
            excluded = excluding
    return not excluded


class Dockerfile(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stages = stages()
        cls.build = cls.stages[0][1]
        cls.runtime = cls.stages[-1][1]
        cls.runtime_pkgs = apt_installs(cls.runtime)

    def test_two_stages_on_bookworm(self):
        self.assertEqual(len(self.stages), 2, [s[0] for s in self.stages])
        for from_line, _ in self.stages:
            self.assertRegex(from_line, r"^FROM debian:bookworm(\s|$)")
        self.assertTrue(any("scripts/setup-deps" in i for i in self.build))
        self.assertTrue(any("CMAKE_BUILD_TYPE=Release" in i for i in self.build))
        self.assertTrue(any(i.startswith("COPY --from=build") for i in self.runtime))

    def test_build_stage_installs_only_build_packages(self):
        setup = [i for i in self.build if "scripts/setup-deps" in i and i.startswith("RUN ")]
        self.assertEqual(len(setup), 1, self.build)
        self.assertIn("--build-only", setup[0])
        cmake = " ".join(i for i in self.build if "cmake " in i)
        self.assertIn("-G Ninja", cmake)
        self.assertIn("--target circumplex-server circumplex", cmake)

    def test_build_context_is_an_allow_list(self):
        self.assertFalse(os.path.exists(os.path.join(REPO, "deploy", "Dockerfile.dockerignore")),
                         "BuildKit would read it instead of the root .dockerignore podman reads")
        patterns = ignore_patterns()
        self.assertEqual(patterns[0][1].pattern, "[^/]*$", "the first pattern must exclude all")
        for path in ("build/server/circumplex-server", "build-asan/x.o", ".git/HEAD",
                     "client/preview/node_modules/three/package.json", "engine/build/x.o",
                     "docs/ALGORITHM.md", "tests/CMakeLists.txt"):
            self.assertFalse(in_context(path, patterns), path)
        # What the Dockerfile copies by name, and the CMakeLists.txt of every
        # folder the top-level CMakeLists.txt adds outside an if().
        needed = ["CMakeLists.txt", "scripts/setup-deps", "models/default.bundle"]
        depth = 0
        with open(os.path.join(REPO, "CMakeLists.txt")) as f:
            for line in f:
                line = line.split("#")[0].strip()
                if re.match(r"if\s*\(", line):
                    depth += 1
                elif re.match(r"endif\s*\(", line):
                    depth -= 1
                m = re.match(r"add_subdirectory\((\S+)\)", line)
                if m and depth == 0:
                    needed.append(m.group(1) + "/CMakeLists.txt")
        self.assertIn("engine/CMakeLists.txt", needed)
        for path in needed:
            self.assertTrue(in_context(path, patterns), path + " is not in the build context")
        for source in ("engine/motion/clip.cc", "server/main.cc", "client/cli/main.cc",
                       "wire/clip_codec.cc", "proto/circumplex/v1/stylizer.proto",
                       "cmake/build_info.h.in"):
            self.assertTrue(in_context(source, patterns), source)

    def test_nginx_image_is_debian_nginx_on_the_same_base(self):
        nginx = stages(os.path.join("deploy", "nginx", "Dockerfile"))
        self.assertEqual(len(nginx), 1)
        self.assertRegex(nginx[0][0], r"^FROM debian:bookworm(\s|$)")
        self.assertIn("nginx", apt_installs(nginx[0][1]))
        entry = [i for i in nginx[0][1] if i.startswith("ENTRYPOINT ")]
        self.assertEqual(len(entry), 1)
        script = os.path.join(REPO, "deploy", "nginx", "render-templates")
        self.assertIn("render-templates", entry[0])
        self.assertTrue(os.access(script, os.X_OK), script + " is not executable")
        with open(script) as f:
            self.assertIn("CIRCUMPLEX_", f.read())

    def test_runtime_has_libraries_only(self):
        self.assertTrue(self.runtime_pkgs, "the runtime stage installs nothing")
        for p in self.runtime_pkgs:
            self.assertFalse(p.endswith("-dev"), p)
            self.assertNotIn(p, ("build-essential", "cmake", "g++", "clang-14", "ninja-build"))
        if shutil.which("apt-cache"):
            for p in self.runtime_pkgs:
                r = subprocess.run(["apt-cache", "show", p], capture_output=True, text=True)
                self.assertEqual(r.returncode, 0, "no bookworm package named %s" % p)

    def test_unprivileged_with_bundle_and_healthcheck(self):
        users = [i.split()[1] for i in self.runtime if i.upper().startswith("USER ")]
        self.assertEqual(len(users), 1)
        self.assertNotIn(users[0].split(":")[0], ("root", "0"))
        self.assertTrue(any(i.startswith("COPY models/default.bundle") for i in self.runtime))
        health = [i for i in self.runtime if i.upper().startswith("HEALTHCHECK ")]
        self.assertEqual(len(health), 1)
        self.assertRegex(health[0], r'CMD \["circumplex", "health"')
        env = " ".join(i for i in self.runtime if i.upper().startswith("ENV "))
        self.assertIn("CIRCUMPLEX_BUNDLE=/usr/share/circumplex/default.bundle", env)
        self.assertIn("CIRCUMPLEX_LISTEN=0.0.0.0:50051", env)
        self.assertTrue(any(i.startswith('ENTRYPOINT ["circumplex-server"') for i in self.runtime))

    def test_runtime_packages_provide_every_linked_library(self):
        if not BINARIES or not (shutil.which("dpkg") and shutil.which("apt-cache")):
            self.skipTest("needs the built binaries, dpkg and apt-cache")
        closure = set(BASE_IMAGE)
        r = subprocess.run(["apt-cache", "depends", "--recurse", "--no-recommends",
                            "--no-suggests", "--no-conflicts", "--no-breaks", "--no-replaces",
                            "--no-enhances"] + self.runtime_pkgs,
                           capture_output=True, text=True, check=True)
        for line in r.stdout.splitlines():
            name = line.strip().split(":")[-1].strip().strip("<>")
            if name:
                closure.add(name.split(":")[0])
        libs = set()
        for binary in BINARIES:
            ldd = subprocess.run(["ldd", binary], capture_output=True, text=True, check=True)
            libs.update(re.findall(r"=> (/\S+)", ldd.stdout))
        # dpkg knows a library by the path its package installed, which on
        # merged-/usr systems may be the /lib or the /usr/lib spelling: ask
        # for both, in one call (dpkg -S is slow per call).
        spellings = {}
        for lib in libs:
            real = os.path.realpath(lib)
            for path in {real, re.sub(r"^/usr/lib/", "/lib/", real),
                         re.sub(r"^/lib/", "/usr/lib/", real)}:
                spellings[path] = lib
        owners = {}
        out = subprocess.run(["dpkg", "-S"] + sorted(spellings), capture_output=True, text=True)
        for line in out.stdout.splitlines():
            pkgs, _, path = line.partition(": ")
            if path in spellings:
                owners[spellings[path]] = pkgs.split(",")[0].split(":")[0].strip()
        missing = []
        for lib in sorted(libs):
            pkg = owners.get(lib)
            if pkg is None:
                missing.append("%s (no Debian package owns it)" % lib)
                continue
            if pkg in closure:
                continue
            # An alternative (e.g. ATLAS here, libblas3 in the image) counts
            # when it provides a name the closure depends on.
            show = subprocess.run(["apt-cache", "show", pkg], capture_output=True, text=True)
            provides = re.search(r"^Provides: (.*)$", show.stdout, re.M)
            names = [p.strip().split()[0] for p in provides.group(1).split(",")] if provides else []
            if not any(n in closure for n in names):
                missing.append("%s (%s)" % (lib, pkg))
        self.assertEqual(missing, [], "libraries the runtime image would lack")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
