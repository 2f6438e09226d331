"""A grammar-aware generator of SceneSpec and StudyDefinition JSON (issue 32), driven by the
proto's own descriptors (the generated modules the Python client imports): it walks the
message's fields (types, nesting, enums, repeated fields) and mutates valid scenes
(deploy/scenes/*.json) one way at a time: out-of-range, huge, tiny, negative and non-finite
numbers, wrong JSON types, unknown and duplicate keys (also a snake_case key beside its
lowerCamel twin), deleted fields, deep nesting, Unicode, and text that is not JSON at all.

Each case is a Case(kind, text, field, category): `field` is the dotted path the mutation
touched (None for text-level damage), so a refusal can be checked to name it. `judge` holds the
rules every verdict must obey (used by py_spec_fuzz.py):
  - a refusal is INVALID_ARGUMENT with a message that starts with a field path (the internal
    "spec_json." prefix optional): a real field of the message, or the unknown key the case
    added; a whole-text refusal ("spec_json: ...", "study: ...") only for text-level damage;
    for a type, unknown-key or duplicate-key case the path ends with the touched field;
  - an accepted spec parses with protobuf's own JSON parser and holds only finite numbers.
"""
import json
import math
import pathlib
import random
import re

from google.protobuf import json_format
from google.protobuf.descriptor import FieldDescriptor as FD

DOUBLES = [0.0, -0.0, -1.0, 1.0, 1e308, -1e308, 5e-324, 1e-300, 1e-12, 1e12, 1e30, 0.5, 2.0, 100.0,
           "NaN", "Infinity", "-Infinity", "1e3", 12345678901234567890, -7]
INTEGERS = [0, -1, 1, 7, 2 ** 31, 2 ** 63 - 1, 2 ** 63, 2 ** 64, -2 ** 63 - 1, "123", "-5", "abc", 1.5,
            1e20, 10 ** 7, 10 ** 9, "9" * 30]
STRINGS = ["", "x", "épsilon ε", "雪", "\u0000", "\U0001F600", "a" * 5000, "none", "epsd", "epsd2",
           "epsd3", "angle_spring", "liggghts", "lammps", "LAMMPS", " epsd2", "\u202e"]
WRONG = [None, True, False, [], {}, [1, 2], {"a": 1}, "1.0", "true", 0, -1e9]
UNKNOWN_KEYS = ["diamter", "dropHeigth", "__proto__", "ε", "", "x" * 300, "seed ", "Diameter", "🙂"]
TEXT_DAMAGE = ["", " ", "null", "[]", "1", '"spec"', "{", "}", "{,}", '{"name":}', "\ufeff{}",
               "{'name': 'x'}", '{"name": "a"} trailing', "NaN", "{\"a\":1}{}", "\x00"]


class Raw(str):
    """JSON text emitted as is (a bare NaN, 1e400, a nesting tower)."""


class Pairs(list):
    """An object given as (key, value) pairs: the way to write a key twice."""


class Case:
    def __init__(self, kind, text, field, category):
        self.kind, self.text, self.field, self.category = kind, text, field, category


def dumps(value, extra=None):
    """JSON text of value, with Raw and Pairs, on one line; extra maps id(dict) to more
    (key, value) pairs written after that object's own (a key written twice)."""
    extra = extra or {}
    if isinstance(value, Raw):
        return str(value)
    if isinstance(value, (Pairs, dict)):
        pairs = list(value.items()) if isinstance(value, dict) else list(value)
        pairs += extra.get(id(value), [])
        return "{" + ",".join(json.dumps(k) + ":" + dumps(v, extra) for k, v in pairs) + "}"
    if isinstance(value, list):
        return "[" + ",".join(dumps(v, extra) for v in value) + "]"
    if isinstance(value, float) and not math.isfinite(value):
        return "NaN"  # not JSON: a text-level case
    return json.dumps(value)


def fields_of(descriptor):
    return list(descriptor.fields)


def is_repeated(field):
    return field.label == FD.LABEL_REPEATED


def value_for(field, rng):
    """A value for field, good or bad: scalars from the pools, messages recursively."""
    if field.type == FD.TYPE_MESSAGE:
        if rng.random() < 0.2:
            return rng.choice(WRONG)
        return random_message(field.message_type, rng, depth=1)
    if field.type in (FD.TYPE_DOUBLE, FD.TYPE_FLOAT):
        pool = DOUBLES
    elif field.type == FD.TYPE_BOOL:
        pool = [True, False, "true", "yes", 0, 1, None]
    elif field.type == FD.TYPE_STRING:
        pool = STRINGS
    else:
        pool = INTEGERS
    if rng.random() < 0.15:
        return rng.choice(WRONG)
    if field.type in (FD.TYPE_DOUBLE, FD.TYPE_FLOAT) and rng.random() < 0.4:
        return rng.choice([1, -1]) * 10 ** rng.uniform(-8, 4)
    return rng.choice(pool)


def random_message(descriptor, rng, depth):
    out = {}
    for field in fields_of(descriptor):
        if rng.random() < 0.5 or depth > 3:
            continue
        name = field.json_name if rng.random() < 0.3 else field.name
        if is_repeated(field) and field.type == FD.TYPE_MESSAGE:
            out[name] = [random_message(field.message_type, rng, depth + 1) for _ in range(rng.randint(0, 3))]
        else:
            out[name] = value_for(field, rng)
    return out


def message_paths(spec, descriptor, prefix=""):
    """(path, container, key, field) of every field present in spec, depth first."""
    found = []
    for field in fields_of(descriptor):
        for key in dict.fromkeys((field.name, field.json_name)):
            if isinstance(spec, dict) and key in spec:
                path = prefix + field.name
                found.append((path, spec, key, field))
                value = spec[key]
                if field.type == FD.TYPE_MESSAGE and is_repeated(field) and isinstance(value, list):
                    for i, item in enumerate(value):
                        found += message_paths(item, field.message_type, f"{path}[{i}].")
                elif field.type == FD.TYPE_MESSAGE and isinstance(value, dict):
                    found += message_paths(value, field.message_type, path + ".")
    return found


def all_field_paths(descriptor, prefix=""):
    """(path, field) of every field the message can hold (repeated messages at index 0)."""
    out = []
    for field in fields_of(descriptor):
        path = prefix + field.name
        out.append((path, field))
        if field.type == FD.TYPE_MESSAGE:
            sub = f"{path}[0]." if is_repeated(field) else path + "."
            out += all_field_paths(field.message_type, sub)
    return out


def set_path(spec, path, value):
    """Sets path (dotted, [i] indexes) in spec, creating objects on the way."""
    parts = re.findall(r"([A-Za-z0-9_]+)(?:\[(\d+)\])?", path)
    node = spec
    for i, (name, index) in enumerate(parts):
        last = i == len(parts) - 1
        if index:
            lst = node.get(name)
            if not isinstance(lst, list) or not lst:
                lst = node[name] = [{}]
            idx = min(int(index), len(lst) - 1)
            if last:
                lst[idx] = value
            else:
                if not isinstance(lst[idx], dict):
                    lst[idx] = {}
                node = lst[idx]
        elif last:
            node[name] = value
        else:
            if not isinstance(node.get(name), dict):
                node[name] = {}
            node = node[name]


def deep_copy(spec):
    return json.loads(json.dumps(spec))


class SpecGenerator:
    """Seeded cases for SceneSpec (kind "spec") and StudyDefinition (kind "study")."""

    def __init__(self, scene_pb2, source_dir, seed):
        self.descriptor = scene_pb2.SceneSpec.DESCRIPTOR
        self.scene_pb2 = scene_pb2
        self.rng = random.Random(seed)
        self.bases = [json.loads(p.read_text()) for p in sorted((pathlib.Path(source_dir) / "deploy" / "scenes").glob("*.json"))]
        self.paths = all_field_paths(self.descriptor)

    def base(self):
        return deep_copy(self.rng.choice(self.bases))

    def spec_case(self):
        rng = self.rng
        op = rng.choices(["value", "wrong_type", "unknown", "duplicate", "delete", "camel", "deep",
                          "text", "truncate", "random", "unicode", "huge_list"],
                         weights=[30, 10, 8, 10, 6, 4, 3, 4, 5, 8, 4, 2])[0]
        return getattr(self, "spec_" + op)()

    def spec_value(self):
        spec = self.base()
        path, field = self.rng.choice(self.paths)
        set_path(spec, path, value_for(field, self.rng))
        return self.finish(spec, path, "value")

    def spec_wrong_type(self):
        spec = self.base()
        path, field = self.rng.choice(self.paths)
        wrong = {FD.TYPE_MESSAGE: [1, "x", True, [1]], FD.TYPE_STRING: [1, True, {}, []],
                 FD.TYPE_BOOL: ["yes", 1, {}, "true"]}.get(field.type, ["x", True, {}, [], "1e3"])
        if is_repeated(field):
            wrong = [1, "x", {}]
        set_path(spec, path, self.rng.choice(wrong))
        return self.finish(spec, path, "wrong_type")

    def spec_unknown(self):
        spec = self.base()
        present = message_paths(spec, self.descriptor)
        messages = [(p, c[k]) for p, c, k, f in present if f.type == FD.TYPE_MESSAGE and isinstance(c[k], dict)]
        key = self.rng.choice(UNKNOWN_KEYS)
        if messages and self.rng.random() < 0.7:
            path, target = self.rng.choice(messages)
            target[key] = 1
            return self.finish(spec, f"{path}.{key}", "unknown")
        spec[key] = 1
        return self.finish(spec, key, "unknown")

    def spec_duplicate(self):
        """A key twice in one object, or a snake_case key beside its lowerCamel twin."""
        spec = self.base()
        present = message_paths(spec, self.descriptor)
        path, container, key, field = self.rng.choice(present)
        twin = key
        if field.name != field.json_name and self.rng.random() < 0.5:
            twin = field.json_name if key == field.name else field.name
        text = dumps(spec, {id(container): [(twin, container[key])]})
        return Case("spec", text, path, "duplicate")

    @staticmethod
    def camel(name):
        head, *rest = name.split("_")
        return head + "".join(r.title() for r in rest)

    def spec_delete(self):
        spec = self.base()
        path, container, key, _ = self.rng.choice(message_paths(spec, self.descriptor))
        del container[key]
        return self.finish(spec, path, "delete")

    def spec_camel(self):
        spec = self.base()
        for path, container, key, field in message_paths(spec, self.descriptor):
            if key == field.name and key in container and field.json_name != field.name and self.rng.random() < 0.5:
                container[field.json_name] = container.pop(key)
        return self.finish(spec, None, "camel")

    def spec_deep(self):
        spec = self.base()
        depth = self.rng.choice([10, 70, 1000, 20000])
        path, field = self.rng.choice(self.paths)
        tower = Raw("[" * depth + "1" + "]" * depth) if self.rng.random() < 0.5 else \
            Raw('{"a":' * depth + "1" + "}" * depth)
        set_path(spec, path, tower)
        return self.finish(spec, path, "deep")

    def spec_text(self):
        text = self.rng.choice(TEXT_DAMAGE)
        if self.rng.random() < 0.3:
            text = bytes(self.rng.randrange(256) for _ in range(self.rng.randint(1, 64))).decode("latin-1")
        return Case("spec", text.replace("\n", " "), None, "text")

    def spec_truncate(self):
        text = dumps(self.base())
        cut = self.rng.randrange(len(text))
        return Case("spec", text[:cut], None, "text")

    def spec_random(self):
        return self.finish(random_message(self.descriptor, self.rng, 0), None, "random")

    def spec_unicode(self):
        spec = self.base()
        spec["name"] = "".join(chr(self.rng.choice([self.rng.randrange(32, 0xD800), self.rng.randrange(0xE000, 0x110000)]))
                               for _ in range(self.rng.randint(0, 200)))
        if self.rng.random() < 0.3:  # a lone surrogate, unescaped: not UTF-8 once encoded
            spec["name"] = Raw('"a\ud800b"')
            return Case("spec", dumps(spec), None, "text")
        return self.finish(spec, "name", "unicode")

    def spec_huge_list(self):
        spec = self.base()
        n = self.rng.choice([0, 1, 100, 5000])
        spec["size_distribution"] = [{"diameter": 0.002, "count": self.rng.choice([1, 10, 10 ** 6])} for _ in range(n)]
        return self.finish(spec, "size_distribution", "huge_list")

    def finish(self, spec, path, category):
        return Case("spec", dumps(spec), path, category)

    # -- studies --------------------------------------------------------------------------

    def study_case(self):
        rng = self.rng
        base = self.base() if rng.random() < 0.9 else rng.choice([{}, [], 1, "x", None, {"a": 1}])
        study = {"name": rng.choice(["s", "", "ε" * 10, 5])}
        if rng.random() < 0.95:
            study["base"] = base
        axes = []
        for _ in range(rng.choice([0, 1, 1, 2, 3])):
            axes.append(self.study_axis())
        study["axes"] = axes
        if rng.random() < 0.5:
            study["replicas"] = rng.choice([
                {"seeds": [rng.choice(INTEGERS) for _ in range(rng.randint(0, 3))]},
                {"count": rng.choice([0, 1, 3, -1, 1000, 2 ** 31])},
                {"impact_points": [{"x": rng.choice(DOUBLES), "z": 0.0}]},
                {"seeds": [1], "count": 2}, {"bogus": 1}, []])
        field = "study"
        if rng.random() < 0.05:
            return Case("study", dumps(study)[: rng.randrange(2, 40)], None, "text")
        return Case("study", dumps(study), field, "study")

    def study_axis(self):
        rng = self.rng
        path, field = rng.choice(self.paths)
        path = path.replace("[0]", "")
        if rng.random() < 0.2:
            path = rng.choice(["projectile.diamter", "", "projectile", "size_distribution.count", "a..b",
                               "projectile.spin.y", "projectile.impact_point", "bed.seed", "ε"])
        if rng.random() < 0.2:
            cases = [{"label": rng.choice(["a", "b", "", "ε"]), "set": {path: value_for(field, rng)}}
                     for _ in range(rng.randint(0, 3))]
            return {"cases": cases}
        axis = {"path": path, "values": [value_for(field, rng) for _ in range(rng.randint(0, 4))]}
        if rng.random() < 0.2:
            axis["zip"] = "z"
        if rng.random() < 0.1:
            axis["name"] = rng.choice(["same", ""])
        return axis


# -- the rules every verdict obeys --------------------------------------------------------

LEADING_PATH = re.compile(r"^([A-Za-z0-9_\[\].]*[A-Za-z0-9_\]]): ")
STUDY_PATH = re.compile(r"^(study(?:[.\[][^:]*)?)(?:: | \()")


def named_path(message):
    """The field path a refusal starts with, without the internal "spec_json." prefix."""
    match = LEADING_PATH.match(message)
    if not match:
        return None
    path = match.group(1)
    return path[len("spec_json."):] if path.startswith("spec_json.") else path


def resolves(path, descriptor):
    """True when path names a field of descriptor (snake_case or lowerCamel, [i] indexes)."""
    node = descriptor
    for part in path.split("."):
        name = re.sub(r"\[\d+\]$", "", part)
        if node is None:
            return False
        field = node.fields_by_name.get(name) or next((f for f in node.fields if f.json_name == name), None)
        if field is None:
            return False
        node = field.message_type
    return True


def last_component(path):
    return re.sub(r"\[\d+\]", "", path.rsplit(".", 1)[-1])


def within(path, field):
    """True when path is field or a path inside it ("projectile.spin.a" in "projectile.spin")."""
    return bool(field) and (path == field or path.startswith(field + ".") or path.startswith(field + "["))


def judge_refusal(case, code, message, descriptor):
    """(category, problem) of a refusal; problem None when it obeys the rules."""
    if code != 3:
        return "other", f"status {code}, not INVALID_ARGUMENT"
    bare = message[len("spec_json."):] if message.startswith("spec_json.") else message
    if case.category == "unknown" and bare.startswith(case.field + ": "):
        return "unknown field", None  # the key as given, whatever its characters
    if case.kind == "spec" and ": unknown field" in bare:  # a key the case (or a value) added
        parent = bare.split(": unknown field", 1)[0].rsplit(".", 1)[0] if "." in bare.split(": ")[0] else ""
        if parent in ("", "spec_json") or resolves(parent, descriptor):
            return "unknown field", None
    if case.kind == "study":  # "study.axes[0] (name) value 1: ...", "study.base: ...", "study: ..."
        match = STUDY_PATH.match(message)
        if not match:
            return "other", "a study refusal does not start with a study field"
        return ("whole text" if match.group(1) == "study" else "study field"), None
    path = named_path(message)
    if path is None and case.field is None and message.strip():
        return "whole text", None  # text that is not a spec has no field (wordings vary)
    if path is None:
        return "other", "the message does not start with a field path"
    if path == "spec_json":
        if case.category in ("text", "deep", "random", "huge_list", "unicode") or case.field is None:
            return "whole text", None
        return "whole text", "a whole-text refusal of a case that only changed one field"
    if within(path, case.field):
        category = {"value": "range", "delete": "required"}.get(case.category, case.category)
        return category, None
    if not resolves(path, descriptor):
        return "field", f"names {path!r}, which is not a field of SceneSpec"
    if case.category in ("wrong_type", "duplicate", "unknown"):
        return case.category, f"names {path!r}, not the {case.category} field {case.field!r}"
    return "range (another field)", None


def finite_numbers(value):
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(finite_numbers(v) for v in value.values())
    if isinstance(value, list):
        return all(finite_numbers(v) for v in value)
    if isinstance(value, str):
        return value not in ("NaN", "Infinity", "-Infinity")
    return True


def judge_acceptance(case, scene_pb2):
    """A problem with an accepted case, or None."""
    if case.kind == "study":
        return None
    if case.category in ("text", "unknown", "duplicate"):
        return f"a {case.category} case was accepted"
    try:
        json_format.Parse(case.text, scene_pb2.SceneSpec())
    except json_format.ParseError as e:
        return f"accepted, but protobuf's own JSON parser refuses it: {e}"
    if not finite_numbers(json.loads(case.text)):
        return "accepted with a non-finite number"
    return None
