"""Job specs: the protobuf JSON form of metachron.v1.JobSpec, and `--set`-style overrides."""
import json
import os
import re

from google.protobuf import json_format
from google.protobuf.descriptor import FieldDescriptor

from metachron.v1 import jobspec_pb2


def load_spec(spec):
    """A JobSpec from a JobSpec (copied), a dict (protobuf JSON form) or a JSON file path."""
    if isinstance(spec, jobspec_pb2.JobSpec):
        out = jobspec_pb2.JobSpec()
        out.CopyFrom(spec)
        return out
    if isinstance(spec, (str, os.PathLike)):
        with open(spec, encoding="utf-8") as f:
            spec = json.load(f)
    return json_format.ParseDict(spec, jobspec_pb2.JobSpec())


class SpecError(ValueError):
    """A spec path or value that does not fit the schema, or a spec a daemon refuses.
    `violations` lists every problem as (field path, description); `path` is the first one's.
    `status` is "INVALID_ARGUMENT" (a bad spec) or "RESOURCE_EXHAUSTED" (a fine spec above the
    daemon's limits)."""

    def __init__(self, path, message, violations=None, status="INVALID_ARGUMENT"):
        self.violations = list(violations) if violations else [(path, message)]
        self.path = self.violations[0][0]
        self.status = status
        if len(self.violations) == 1:
            text = f"{self.path}: {self.violations[0][1]}"
        else:
            text = f"{len(self.violations)} problems:" + "".join(f"\n  {f}: {d}" for f, d in self.violations)
        super().__init__(text)


class UnknownEnumValue(SpecError):
    """An enum field given a name it does not have; `allowed` lists the names it has."""

    def __init__(self, path, value, allowed):
        super().__init__(path, f"'{value}' is not one of {', '.join(allowed)}")
        self.value = value
        self.allowed = list(allowed)


_STEP = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def _steps(path):
    out = []
    for part in path.split("."):
        m = _STEP.match(part)
        if not m:
            raise SpecError(path, f"'{part}' is not a field name or name[index]")
        out.append((m.group(1), int(m.group(2)) if m.group(2) is not None else None))
    return out


def _scalar(fd, value, path):
    """The value to store in a scalar field: an enum's number from its name (or number)."""
    if fd.enum_type is None:
        return value
    ev = fd.enum_type.values_by_name.get(value) if isinstance(value, str) else \
        fd.enum_type.values_by_number.get(value)
    if ev is None:
        raise UnknownEnumValue(path, value, [v.name for v in fd.enum_type.values])
    return ev.number


def _check_index(path, index, size):
    if index > size:
        raise SpecError(path, f"index {index} is past the end (the list has {size} items; index {size} appends)")


def _set_item(items, index, value, path):
    """items[index] = value; the index equal to the length appends (like the CLI's --set)."""
    _check_index(path, index, len(items))
    if index == len(items):
        items.append(value)
    else:
        items[index] = value


def _message_item(items, index, path):
    """Item `index` of a repeated message field; the index equal to the length adds one."""
    _check_index(path, index, len(items))
    return items.add() if index == len(items) else items[index]


def set_path(spec, path, value):
    """Sets a field by its protobuf path, like the CLI's --set: set_path(s, "field.magnitude_t", 0.04).

    Enums take their name ("IMPLICIT"; an unknown one raises UnknownEnumValue with the allowed
    names); magnetization.per_cilium_deg and other repeated fields take a list, or one item by
    index ("magnetization.per_cilium_deg[3]", "constraints.clamped[0].max_m.z"; the index equal
    to the length appends). Nested messages are created on demand. Raises SpecError (a
    ValueError) naming the path for anything that does not fit the schema.
    """
    steps = _steps(path)
    msg = spec
    here = ""
    for k, (name, index) in enumerate(steps):
        last = k + 1 == len(steps)
        fd = msg.DESCRIPTOR.fields_by_name.get(name)
        here = f"{here}.{name}" if here else name
        if fd is None:
            known = ", ".join(f.name for f in msg.DESCRIPTOR.fields)
            raise SpecError(here, f"unknown field (fields of {msg.DESCRIPTOR.full_name}: {known})")
        is_list_value = fd.message_type is not None and fd.message_type.full_name == "google.protobuf.ListValue"
        repeated = fd.label == FieldDescriptor.LABEL_REPEATED
        if is_list_value and last:
            lv = getattr(msg, name)
            if index is not None:
                _set_item(lv, index, float(value), here)
            else:
                lv.Clear()
                lv.extend([float(v) for v in value])
            return spec
        if index is not None and not repeated:
            raise SpecError(here, f"is not a list; drop the [{index}]")
        if not last:
            if fd.message_type is None:
                raise SpecError(here, "is a value, not a message; nothing is below it")
            if repeated:
                if index is None:
                    raise SpecError(here, f"is a list of messages; address an item as {here}[N]")
                msg = _message_item(getattr(msg, name), index, here)
                here += f"[{index}]"
            else:
                msg = getattr(msg, name)
            continue
        if repeated and fd.message_type is None:
            items = getattr(msg, name)
            if index is not None:
                _set_item(items, index, _scalar(fd, value, here), here)
            else:
                new = [_scalar(fd, v, here) for v in value]
                del items[:]
                items.extend(new)
        elif repeated:
            items = getattr(msg, name)
            if index is not None:
                json_format.ParseDict(value, _message_item(items, index, here))
            else:
                del items[:]
                for v in value:
                    json_format.ParseDict(v, items.add())
        elif fd.message_type is not None:
            json_format.ParseDict(value, getattr(msg, name))
        else:
            try:
                setattr(msg, name, _scalar(fd, value, here))
            except (TypeError, ValueError) as e:
                if isinstance(e, SpecError):
                    raise
                raise SpecError(here, f"{value!r} does not fit this field ({e})") from None
    return spec
