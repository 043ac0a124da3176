"""The shipped nginx configuration (docker/nginx/nginx.conf) rendered for a test on loopback.

Only the directives marked "# rendered" change: the listen address, the upstream, the user,
the pid file, the logs and the temp paths. Each must be found exactly once, uncommented, and
no other line changes, so the test runs the limits and timeouts that production runs.

    /usr/bin/python3 render_conf.py SHIPPED OUT --dir D --listen 127.0.0.1:P --upstream 127.0.0.1:Q
"""

import argparse
import getpass
import os
import re
import sys

MARK = "# rendered"

# directive -> how to render its arguments (dir, listen, upstream) -> new arguments.
RULES = {
    "user": lambda a: getpass.getuser(),
    "pid": lambda a: f"{a.dir}/nginx.pid",
    "error_log": lambda a: f"{a.dir}/error.log warn",
    "access_log": lambda a: f"{a.dir}/access.log",
    "client_body_temp_path": lambda a: f"{a.dir}/body",
    "proxy_temp_path": lambda a: f"{a.dir}/proxy",
    "fastcgi_temp_path": lambda a: f"{a.dir}/fastcgi",
    "uwsgi_temp_path": lambda a: f"{a.dir}/uwsgi",
    "scgi_temp_path": lambda a: f"{a.dir}/scgi",
    "server": lambda a: a.upstream,  # the upstream's server line
    "listen": lambda a: a.listen,
}

LINE = re.compile(r"^(\s*)([a-z_]+)\s+[^;#]*;(\s*)" + re.escape(MARK) + r"\s*$")


class RenderError(Exception):
    pass


def render(text, args):
    """The rendered text; RenderError when a marked line is malformed, unknown or repeated,
    or when a rule found no line."""
    seen = {}
    out = []
    for number, line in enumerate(text.splitlines(keepends=True), 1):
        if not line.rstrip().endswith(MARK):
            out.append(line)
            continue
        m = LINE.match(line.rstrip("\n"))
        if not m:
            raise RenderError(f"line {number}: a '{MARK}' line must be one uncommented directive: {line.strip()}")
        indent, name, gap = m.group(1), m.group(2), m.group(3)
        if name not in RULES:
            raise RenderError(f"line {number}: no rendering rule for directive '{name}'")
        if name in seen:
            raise RenderError(f"line {number}: directive '{name}' marked twice (first on line {seen[name]})")
        seen[name] = number
        out.append(f"{indent}{name} {RULES[name](args)};{gap}{MARK}\n")
    missing = sorted(set(RULES) - set(seen))
    if missing:
        raise RenderError("no marked line for: " + ", ".join(missing))
    return "".join(out)


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("shipped")
    p.add_argument("out")
    p.add_argument("--dir", required=True, help="pid, logs and temp paths go here")
    p.add_argument("--listen", required=True, help="address:port nginx listens on")
    p.add_argument("--upstream", required=True, help="address:port of bikestab")
    return p.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    with open(args.shipped, encoding="utf-8") as f:
        text = f.read()
    try:
        rendered = render(text, args)
    except RenderError as e:
        print(f"{args.shipped}: {e}", file=sys.stderr)
        return 1
    os.makedirs(args.dir, exist_ok=True)
    with open(args.out, "w", encoding="utf-8") as f:
        f.write(rendered)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
