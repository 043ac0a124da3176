"""render_conf.py: the shipped configuration changes only in its marked lines, and a marked
line that the renderer cannot place is an error rather than a silently different proxy.

    /usr/bin/python3 render_conf_test.py SHIPPED_CONF NGINX
"""

import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import render_conf  # noqa: E402

SHIPPED, NGINX = sys.argv[1], sys.argv[2]
del sys.argv[1:3]


def args(tmp="/tmp/x"):
    return render_conf.parse_args(["in", "out", "--dir", tmp, "--listen", "127.0.0.1:1234", "--upstream",
                                   "127.0.0.1:5678"])


class RenderTest(unittest.TestCase):
    def setUp(self):
        with open(SHIPPED, encoding="utf-8") as f:
            self.text = f.read()

    def test_only_marked_lines_change(self):
        before = self.text.splitlines()
        after = render_conf.render(self.text, args()).splitlines()
        self.assertEqual(len(before), len(after))
        changed = [(b, a) for b, a in zip(before, after) if b != a]
        # user may render to itself (www-data); every other rule changes its line.
        self.assertGreaterEqual(len(changed), len(render_conf.RULES) - 1)
        for b, a in changed:
            self.assertTrue(b.rstrip().endswith(render_conf.MARK), b)
            self.assertEqual(b.split()[0], a.split()[0])  # the same directive
        self.assertIn("    listen 127.0.0.1:1234;", after[[i for i, b in enumerate(before) if "listen 8080" in b][0]])
        self.assertIn("server 127.0.0.1:5678;", "\n".join(after))
        self.assertIn("pid /tmp/x/nginx.pid;", "\n".join(after))

    def test_rendered_file_is_valid_nginx(self):
        with tempfile.TemporaryDirectory() as tmp:
            conf = os.path.join(tmp, "nginx.conf")
            with open(conf, "w") as f:
                f.write(render_conf.render(self.text, args(tmp)))
            r = subprocess.run([NGINX, "-t", "-p", tmp, "-c", conf, "-e", f"{tmp}/error.log"], capture_output=True,
                               text=True)
            self.assertEqual(r.returncode, 0, r.stderr)

    def test_marked_line_missing(self):
        text = re.sub(r"(proxy_temp_path \S+;)\s*# rendered", r"\1", self.text)
        self.assertNotEqual(text, self.text)
        with self.assertRaisesRegex(render_conf.RenderError, "no marked line for: proxy_temp_path"):
            render_conf.render(text, args())

    def test_marked_line_twice(self):
        text = self.text + "listen 9999;  # rendered\n"
        with self.assertRaisesRegex(render_conf.RenderError, "directive 'listen' marked twice"):
            render_conf.render(text, args())

    def test_commented_marked_line(self):
        text = self.text + "# listen 443 ssl;  # rendered\n"
        with self.assertRaisesRegex(render_conf.RenderError, "must be one uncommented directive"):
            render_conf.render(text, args())

    def test_unknown_directive(self):
        text = self.text + "root /srv;  # rendered\n"
        with self.assertRaisesRegex(render_conf.RenderError, "no rendering rule for directive 'root'"):
            render_conf.render(text, args())


if __name__ == "__main__":
    unittest.main()
