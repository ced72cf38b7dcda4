#!/usr/bin/env python3
"""Reads an MCAP file with the independent `mcap` package and checks every
channel against its declared schema: a `jsonschema` schema must parse and be
a valid JSON Schema, and each of its messages must be JSON valid under it; a
`protobuf` schema must be a FileDescriptorSet holding the named message, and
each message must decode as it. Prints one JSON object: per topic its schema
name, encodings and message count, the decoded JSON messages of the topics
named with --dump, and the errors found (none when the file is sound).

Usage: mcap_check.py FILE [--dump TOPIC ...]
"""
import argparse
import json
import sys

import jsonschema
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader


def protobuf_class(schema):
    fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for f in fds.file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("file")
    p.add_argument("--dump", action="append", default=[])
    a = p.parse_args()
    topics, dumped, errors = {}, {}, []
    decoders = {}
    with open(a.file, "rb") as f:
        for schema, channel, msg in make_reader(f).iter_messages():
            t = channel.topic
            if t not in decoders:
                topics[t] = {
                    "schema": schema.name if schema else None,
                    "schema_encoding": schema.encoding if schema else None,
                    "message_encoding": channel.message_encoding,
                    "count": 0,
                }
                try:
                    if schema is None:
                        raise ValueError("no schema")
                    if schema.encoding == "jsonschema" and channel.message_encoding == "json":
                        js = json.loads(schema.data)
                        jsonschema.Draft202012Validator.check_schema(js)
                        v = jsonschema.Draft202012Validator(js)
                        decoders[t] = lambda d, v=v: (v.validate(json.loads(d)), json.loads(d))[1]
                    elif schema.encoding == "protobuf" and channel.message_encoding == "protobuf":
                        cls = protobuf_class(schema)
                        decoders[t] = lambda d, cls=cls: (cls.FromString(d), None)[1]
                    else:
                        raise ValueError(f"unexpected encodings {schema.encoding}/{channel.message_encoding}")
                except Exception as e:  # noqa: BLE001 - reported, not hidden
                    errors.append(f"{t}: schema: {e}")
                    decoders[t] = None
            topics[t]["count"] += 1
            dec = decoders[t]
            if dec is None:
                continue
            try:
                v = dec(msg.data)
                if t in a.dump:
                    dumped.setdefault(t, []).append({"log_time": msg.log_time, "data": v})
            except Exception as e:  # noqa: BLE001
                errors.append(f"{t}: message {msg.sequence}: {e}")
    json.dump({"topics": topics, "messages": dumped, "errors": errors[:20]}, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
