"""docker/compose.yaml checked offline (no Docker engine here, and Debian's docker client has no
`compose config`): a YAML parse, then the references between the stack's parts: services,
networks, volumes, secrets, build files, the nginx upstream and ports, and every flag of the
bikestab command against `bikestab serve --help`. Not checked: that the images build and the
stack starts (docs/DEPLOY.md says how to try it where Docker runs).

    /usr/bin/python3 compose_test.py REPO_ROOT BIKESTAB_BINARY
"""

import os
import re
import subprocess
import sys
import unittest

import yaml  # Debian's python3-yaml

ROOT, BIKESTAB = sys.argv[1], sys.argv[2]
del sys.argv[1:3]
DOCKER = os.path.join(ROOT, "docker")


def load():
    with open(os.path.join(DOCKER, "compose.yaml"), encoding="utf-8") as f:
        return yaml.safe_load(f)


def option(command, flag):
    """Every value given to `flag` in an argv list."""
    return [command[i + 1] for i, a in enumerate(command[:-1]) if a == flag]


def interpolate(value):
    """Compose's ${VAR:-default} with the variable unset."""
    return re.sub(r"\$\{[A-Z_]+:-([^}]*)\}", r"\1", value)


class ComposeTest(unittest.TestCase):
    def setUp(self):
        self.c = load()
        self.services = self.c["services"]
        self.bikestab = self.services["bikestab"]
        self.nginx = self.services["nginx"]
        with open(os.path.join(DOCKER, "nginx", "nginx.conf"), encoding="utf-8") as f:
            self.conf = f.read()

    def test_only_nginx_is_published(self):
        self.assertNotIn("ports", self.bikestab, "bikestab must listen only on the compose network")
        self.assertEqual(self.bikestab["expose"], ["8080"])
        self.assertIn("8080:8080", self.nginx["ports"])

    def test_references_resolve(self):
        for name, s in self.services.items():
            for net in s.get("networks", []):
                self.assertIn(net, self.c["networks"], f"{name}: network {net}")
            for vol in s.get("volumes", []):
                source = vol.split(":")[0]
                if not source.startswith((".", "/")):
                    self.assertIn(source, self.c["volumes"], f"{name}: volume {source}")
            for secret in s.get("secrets", []):
                self.assertIn(secret, self.c["secrets"], f"{name}: secret {secret}")
            for dep in s.get("depends_on", {}):
                self.assertIn(dep, self.services, f"{name}: depends_on {dep}")
            build = s["build"]
            context = os.path.normpath(os.path.join(DOCKER, build["context"]))
            self.assertEqual(context, os.path.normpath(ROOT), f"{name}: the build context is the repository")
            dockerfile = os.path.join(context, build["dockerfile"])
            self.assertTrue(os.path.isfile(dockerfile), dockerfile)
            with open(dockerfile, encoding="utf-8") as f:
                for src in re.findall(r"^COPY (?!--from)(\S+) ", f.read(), re.M):
                    if src != ".":
                        self.assertTrue(os.path.exists(os.path.join(context, src)), f"{dockerfile}: COPY {src}")
        self.assertEqual(self.nginx["depends_on"]["bikestab"]["condition"], "service_healthy")

    def test_secret_file_is_not_committed(self):
        path = self.c["secrets"]["bikestab_token"]["file"]
        rel = os.path.relpath(os.path.normpath(os.path.join(DOCKER, path)), ROOT)
        r = subprocess.run(["git", "-C", ROOT, "check-ignore", "-q", rel])
        self.assertEqual(r.returncode, 0, f"{rel} must be ignored by git")

    def test_bikestab_command(self):
        cmd = [interpolate(str(a)) for a in self.bikestab["command"]]
        self.assertEqual(cmd[:2], ["bikestab", "serve"])
        self.assertEqual(option(cmd, "--host"), ["0.0.0.0"])
        self.assertEqual(option(cmd, "--token-file"), ["/run/secrets/bikestab_token"])
        self.assertIn("localhost", option(cmd, "--allow-host"))
        self.assertNotIn("--token", cmd, "never the token itself on the command line")
        db = option(cmd, "--db")[0]
        mounts = [v.split(":")[1] for v in self.bikestab["volumes"]]
        self.assertTrue(any(db.startswith(m + "/") for m in mounts), f"--db {db} lies in a volume")
        # The nginx upstream is this service on this port; nginx listens where it is published.
        port = option(cmd, "--port")[0]
        self.assertRegex(self.conf, rf"\n\s*server bikestab:{port};")
        published = self.nginx["ports"][0].split(":")[-1]
        self.assertRegex(self.conf, rf"\n\s*listen {published};")

    def test_flags_exist(self):
        cmd = [str(a) for a in self.bikestab["command"]]
        help_text = subprocess.run([BIKESTAB, "serve", "--help"], capture_output=True, text=True).stdout
        known = set(re.findall(r"(--[a-z][a-z-]*)", help_text))
        for flag in [a for a in cmd if a.startswith("--")]:
            self.assertIn(flag, known, f"`bikestab serve` has no {flag}")

    def test_nofile_covers_nginx(self):
        want = int(re.search(r"\n\s*worker_rlimit_nofile (\d+);", self.conf).group(1))
        self.assertGreaterEqual(int(self.nginx["ulimits"]["nofile"]), want)


if __name__ == "__main__":
    unittest.main()
