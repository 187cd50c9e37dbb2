"""Job specs: the protobuf JSON form of metachron.v1.JobSpec, and `--set`-style overrides."""
import json
import os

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


def set_path(spec, path, value):
    """Sets a field by its protobuf path, like the CLI's --set: set_path(s, "field.magnitude_t", 0.04).

    Enums take their name ("IMPLICIT"); magnetization.per_cilium_deg and other repeated fields
    take a list. Nested messages are created on demand.
    """
    *parents, leaf = path.split(".")
    msg = spec
    for name in parents:
        fd = msg.DESCRIPTOR.fields_by_name.get(name)
        if fd is None or fd.message_type is None:
            raise ValueError(f"{path}: no message field '{name}'")
        msg = getattr(msg, name)
    fd = msg.DESCRIPTOR.fields_by_name.get(leaf)
    if fd is None:
        raise ValueError(f"{path}: no field '{leaf}' in {msg.DESCRIPTOR.full_name}")
    if fd.message_type is not None and fd.message_type.full_name == "google.protobuf.ListValue":
        getattr(msg, leaf).Clear()
        getattr(msg, leaf).extend(list(value))
    elif fd.label == FieldDescriptor.LABEL_REPEATED:
        del getattr(msg, leaf)[:]
        getattr(msg, leaf).extend(value)
    elif fd.enum_type is not None and isinstance(value, str):
        setattr(msg, leaf, fd.enum_type.values_by_name[value].number)
    elif fd.message_type is not None:
        json_format.ParseDict(value, getattr(msg, leaf))
    else:
        setattr(msg, leaf, value)
    return spec
