"""YAML loading that remembers line numbers, so a bad file is reported as file:line: field.

Every YAML input of iropro (the workcell, scenes, scenarios) goes through here, because users
edit these files by hand and deserve to be told where the mistake is, not just that there is one.
"""
import re

import yaml


class _Loader(yaml.SafeLoader):
    """YAML 1.2-style booleans: only true/false. Under YAML 1.1 the predicate name `on` (and
    yes/no/off) silently becomes a boolean, which is the last thing a workcell file wants."""


_Loader.yaml_implicit_resolvers = {
    ch: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for ch, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver("tag:yaml.org,2002:bool",
                              re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))


class InputError(ValueError):
    """Bad user input, located: source (file or name), line (1-based, or None) and field path."""

    def __init__(self, source, line, field, message):
        self.source = source
        self.line = line
        self.field = field
        self.message = message
        where = source if line is None else f"{source}:{line}"
        super().__init__(f"{where}: {field}: {message}" if field else f"{where}: {message}")


class YamlDoc:
    """A parsed YAML document plus the line of every field, addressed like 'a.b[2].c'."""

    def __init__(self, data, lines, source):
        self.data = data
        self._lines = lines
        self.source = source

    def line(self, field):
        """Line of a field, or of its nearest ancestor that exists (a missing key's parent)."""
        while field:
            if field in self._lines:
                return self._lines[field]
            cut = max(field.rfind("."), field.rfind("["))
            field = field[:cut] if cut > 0 else ""
        return self._lines.get("", 1)

    def error(self, field, message):
        return InputError(self.source, self.line(field), field, message)


def _convert(node, path, lines, source):
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out = {}
        for key_node, value_node in node.value:
            key = _scalar(key_node)
            sub = f"{path}.{key}" if path else str(key)
            if key in out:
                raise InputError(source, key_node.start_mark.line + 1, sub, "duplicate key")
            out[key] = _convert(value_node, sub, lines, source)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(v, f"{path}[{i}]", lines, source) for i, v in enumerate(node.value)]
    # Scalars: let the safe constructor decide int/float/bool/null/str.
    return _scalar(node)


def _scalar(node):
    loader = _Loader("")
    try:
        return loader.construct_object(node, deep=True)
    finally:
        loader.dispose()


def load_text(text, source="<string>"):
    """Parse YAML text into a YamlDoc; syntax errors become InputError with the line."""
    try:
        node = yaml.compose(text, Loader=_Loader)
        lines = {}
        data = {} if node is None else _convert(node, "", lines, source)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(source, line, "", f"YAML syntax error: {problem}") from None
    except RecursionError:
        raise InputError(source, None, "", "nested too deeply to be a hand-written file") from None
    return YamlDoc(data, lines, source)


MAX_TEXT_BYTES = 64 * 1024 * 1024


def read_text(path, max_bytes=MAX_TEXT_BYTES):
    """A whole text file as str, or an InputError that says why not: missing, unreadable, a
    folder, larger than max_bytes, or not UTF-8 text (a binary file given by mistake, with the
    line of the first bad byte)."""
    try:
        with open(path, "rb") as f:
            raw = f.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(path, None, "", f"cannot read: {exc.strerror}") from None
    if len(raw) > max_bytes:
        raise InputError(path, None, "", f"larger than {max_bytes // (1024 * 1024)} MB: "
                                         f"not a file iropro reads")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputError(path, line, "", f"not UTF-8 text (byte {exc.start}): a binary file?") \
            from None
    if "\0" in text:
        line = text.count("\n", 0, text.index("\0")) + 1
        raise InputError(path, line, "", "contains NUL bytes: a binary file, not text")
    return text


def load_file(path):
    return load_text(read_text(path), path)
