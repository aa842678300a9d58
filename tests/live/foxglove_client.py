#!/usr/bin/env python3
"""An independent Foxglove WebSocket client for the live-run test.

Connects to URL with the subprotocol foxglove.sdk.v1, waits for the server info and the channel
advertisements, subscribes to /tf, decodes one message with the schema the server advertised
(protobuf, from its FileDescriptorSet) and prints what it saw as one JSON object.
Retries the connection for up to 20 s while the server starts. Needs `websockets` and `protobuf`.
"""

import asyncio
import base64
import json
import struct
import sys
import time

import websockets
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01


async def connect(url):
    deadline = time.monotonic() + 20
    while True:
        try:
            return await websockets.connect(url, subprotocols=[SUBPROTOCOL])
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.1)


def message_class(channel):
    files = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    descriptor = pool.FindMessageTypeByName(channel["schemaName"])
    return message_factory.GetMessageClass(descriptor)


async def main(url):
    ws = await connect(url)
    info, channels = None, {}
    while info is None or "/tf" not in channels or "/scene" not in channels:
        text = await asyncio.wait_for(ws.recv(), 20)
        if isinstance(text, bytes):
            continue
        m = json.loads(text)
        if m["op"] == "serverInfo":
            info = m
        elif m["op"] == "advertise":
            for c in m["channels"]:
                channels[c["topic"]] = c
    wanted = {1: channels["/tf"], 2: channels["/scene"]}
    await ws.send(json.dumps({
        "op": "subscribe",
        "subscriptions": [{"id": k, "channelId": c["id"]} for k, c in wanted.items()],
    }))
    classes = {k: message_class(c) for k, c in wanted.items()}
    decoded = {}
    while len(decoded) < len(wanted):
        data = await asyncio.wait_for(ws.recv(), 20)
        if not isinstance(data, bytes) or data[0] != MESSAGE_DATA:
            continue
        subscription, stamp = struct.unpack_from("<IQ", data, 1)
        if subscription not in decoded:
            decoded[subscription] = (classes[subscription].FromString(data[13:]), stamp)
    tf, tf_stamp = decoded[1]
    scene, _ = decoded[2]
    print(json.dumps({
        "subprotocol": ws.subprotocol,
        "server": info["name"],
        "topics": sorted(channels),
        "tf_encoding": wanted[1]["encoding"],
        "tf_schema": wanted[1]["schemaName"],
        "tf_frames": sorted(t.child_frame_id for t in tf.transforms),
        "tf_time_ns": tf_stamp,
        "scene_entities": len(scene.entities),
    }))
    await ws.close()


asyncio.run(main(sys.argv[1]))
