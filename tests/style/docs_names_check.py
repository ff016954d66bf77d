#!/usr/bin/env python3
"""The docs name only what the tree has.

    tests/style/docs_names_check.py [--root DIR] [FILE.md ...]

docs/architecture.md: every backticked code name (identifier, ns::Name, file or folder path, flag) must occur in
the git-tracked sources (Markdown aside) or exist as a path. README.md and every docs/*.md: backticked paths,
link targets and flags likewise. Everywhere: no absolute path of a machine and no history words. Files given
on the command line are checked as if they were docs/architecture.md. Exit status 1 names every miss.
"""
import argparse
import fnmatch
import os
import re
import subprocess
import sys

HISTORY = re.compile(r"\b(round (?:one|two|three|four|five)|what changed|previously|no longer|used to|went from|fell from|the former|"
                     r"as before|(?:is|are) now|now (?:is|are|answers|takes|runs|holds)|before and after)\b", re.I)
MACHINE = re.compile(r"(?<![\w.])/(?:work|home|root)(?:/[\w.-]+)+")
EXTENSIONS = (".cpp", ".h", ".py", ".md", ".json", ".sh", ".sql", ".yaml", ".conf", ".txt", ".mjs", ".js", ".html",
              ".in", ".toml", ".png", ".bin")
URL_ROOTS = ("/v1", "/metrics", "/")


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True, capture_output=True).stdout
        return [f for f in out.decode().split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        return [os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) if ".git" not in d
                for f in fs]


def source_text(root, files):
    parts = []  # one text per file
    for f in files:
        if f.endswith(".md") or f.startswith(("tests/fixtures/", "tests/style/docs_names_check")):
            continue
        path = os.path.join(root, f)
        try:
            if os.path.getsize(path) > 2_000_000:
                continue
            with open(path, encoding="utf-8") as fh:
                parts.append(fh.read())
        except (OSError, UnicodeDecodeError):
            continue
    return parts


class Tree:
    def __init__(self, root):
        self.root = root
        self.files = tracked_files(root)
        self.dirs = {os.path.dirname(f) for f in self.files}
        self.dirs |= {d[:i] for d in list(self.dirs) for i in range(len(d)) if d[i] == "/"}
        self.basenames = {os.path.basename(f) for f in self.files}
        self.texts = source_text(root, self.files)
        self.text = "\n".join(self.texts)
        self._words = None
        self.top = {f.split("/")[0] for f in self.files if "/" in f}

    def ignored(self, path):
        """A path git ignores: a build output or a store, named but never tracked."""
        try:
            return subprocess.run(["git", "-C", self.root, "check-ignore", "-q", "--no-index", path]).returncode == 0
        except OSError:
            return False

    def words(self):
        if self._words is None:
            self._words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", self.text))
        return self._words

    def has_path(self, path, doc_dir):
        nested = "/" in path
        path = path.rstrip("/")
        if not path or path == ".":
            return True
        pattern = re.sub(r"<[^>]*>|\bNAME\b|\{[^}]*\}", "*", path)
        for candidate in (pattern, os.path.normpath(os.path.join(doc_dir, pattern))):
            if "*" in candidate:
                if any(fnmatch.fnmatch(f, candidate) or fnmatch.fnmatch(f, candidate + "/*") for f in self.files):
                    return True
            elif candidate in self.files or candidate in self.dirs:
                return True
        # a path within a room, as written inside that room's folder ("include/roadmap/core/metric.h")
        return nested and any(fnmatch.fnmatch(f, "*/" + pattern) or fnmatch.fnmatch(f, "*/" + pattern + "/*")
                                      for f in self.files)

    def has_flag(self, flag):
        name = flag.split("=")[0].split()[0]
        if name.startswith("-D"):
            return name[2:] in self.words()
        return re.search(re.escape(name) + r"(?![\w-])", self.text) is not None or (
            name.startswith("--") and re.search(r'"' + re.escape(name[2:]) + r'"', self.text) is not None)

    def has_name(self, name):
        name = name[:-2] if name.endswith("()") else name
        parts = name.split("::")
        if not all(p in self.words() for p in parts):
            return False
        # Outer::inner: some source spells it so, or declares inner within the body of class, struct or namespace Outer
        return len(parts) == 1 or name in self.text or self.declared_within(parts[-2], parts[-1])

    def declared_within(self, outer, inner):
        # "namespace roadmap::tile" declares within tile too
        head = re.compile(r"\b(?:class|struct|namespace)\s+(?:alignas\(\d+\)\s+)?(?:\w+::)*%s\b[^;{]*\{" % re.escape(outer))
        word = re.compile(r"\b%s\b" % re.escape(inner))
        for text in self.texts:
            for m in head.finditer(text):
                depth, i = 1, m.end()
                while depth and i < len(text):
                    depth += {"{": 1, "}": -1}.get(text[i], 0)
                    i += 1
                if word.search(text, m.end(), i):
                    return True
        return False


def looks_like_path(token):
    return ("/" in token and not token.startswith(URL_ROOTS) and " " not in token) or token.endswith(EXTENSIONS)


def check_doc(tree, doc, strict, rel=None):
    """Misses of one Markdown file, as 'file:line: reason' strings. strict: every code name, else paths and flags.
    rel: where in the tree the file stands (links are relative to it)."""
    misses = []
    rel = rel or os.path.relpath(doc, tree.root)
    doc_dir = os.path.dirname(rel)
    with open(doc, encoding="utf-8") as f:
        lines = f.read().split("\n")
    fenced = False
    for number, line in enumerate(lines, 1):
        where = "%s:%d" % (rel, number)
        for m in MACHINE.finditer(line):
            misses.append("%s: a machine path: %s" % (where, m.group(0)))
        if tree.root != "/" and tree.root in line:
            misses.append("%s: the checkout's own absolute path" % where)
        for m in HISTORY.finditer(line):
            misses.append("%s: history words: %r" % (where, m.group(0)))
        if line.lstrip().startswith("```"):
            fenced = not fenced
        if fenced or line.startswith("    "):
            for flag in re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", line) if line.lstrip().startswith(
                    ("build/", "roadmap-", "scripts/", "python3 scripts", "python3 tests")) else []:
                if not tree.has_flag(flag):
                    misses.append("%s: no flag %s in the sources" % (where, flag))
            continue
        for target in re.findall(r"\]\(([^)\s]+)\)", line):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            path = target.split("#")[0]
            if not tree.has_path(path, doc_dir):
                misses.append("%s: the link %s leads nowhere" % (where, target))
        for token in re.findall(r"`([^`]+)`", line):
            token = token.strip()
            if re.fullmatch(r"--?[A-Za-z][\w-]*(=\S*)?( \S+)?", token) and (strict or token.startswith("--")):
                if not tree.has_flag(token):
                    misses.append("%s: no flag %s in the sources" % (where, token))
            elif looks_like_path(token):
                token = token.split("#")[0]
                if re.search(r"[\"'(){},=+ ]", token) or token.startswith(("/", "~", "http", ".")) or not token:
                    continue
                if not strict and ("/" not in token or token.split("/")[0] not in tree.top):
                    continue  # a name of something else (a message type, a media type), or a bare file name
                if tree.ignored(token.rstrip("/")):
                    continue
                if not (tree.has_path(token, doc_dir) or ("/" not in token and token in tree.basenames)):
                    misses.append("%s: no path %s in the tree" % (where, token))
            elif strict and re.fullmatch(r"[A-Za-z_][\w]*(::[A-Za-z_~][\w]*)*(\(\))?", token):
                if not tree.has_name(token):
                    misses.append("%s: no name %s in the sources" % (where, token))
            elif strict and re.fullmatch(r"[a-z][a-z0-9]*(-[a-z0-9]+)+", token):
                if re.search(r"(?<![\w-])" + re.escape(token) + r"(?![\w-])", tree.text) is None:
                    misses.append("%s: no name %s in the sources" % (where, token))
    return misses


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    ap.add_argument("files", nargs="*", help="Markdown files to check strictly (default: docs/architecture.md)")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    tree = Tree(root)
    strict = [os.path.abspath(f) for f in args.files] or [os.path.join(root, "docs", "architecture.md")]
    docs = [os.path.join(root, "README.md")] + sorted(
        os.path.join(root, "docs", f) for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
    misses = []
    for doc in strict:
        misses += check_doc(tree, doc, True, os.path.join("docs", "architecture.md") if args.files else None)
    if not args.files:
        for doc in docs:
            if doc not in strict:
                misses += check_doc(tree, doc, False)
    for m in misses:
        print(m)
    print("%d miss(es) in %d file(s)" % (len(misses), len(strict) + (0 if args.files else len(docs) - 1)))
    return 1 if misses else 0


if __name__ == "__main__":
    sys.exit(main())
