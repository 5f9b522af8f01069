"""Drives a controller class written in Python in quadcog's own process
(``Scenario.with_controller``), as ``quadcog_controller.serve`` drives one
in a process of its own: the same hello and welcome, the same frames
decoded by the same helper, a call in place of each pipe exchange."""

import json

import quadcog_controller as qc


def start(cls, hello):
    """One run's controller of ``cls`` from the hello line: the welcome
    line and the controller."""
    controller = cls(json.loads(hello))
    welcome = {
        "protocol": qc.PROTOCOL,
        "role": "controller",
        "name": controller.name,
        "version": controller.version,
        "output": controller.output,
    }
    return json.dumps(welcome), controller


def answer(controller, frame):
    """The answer to one frame (the tag first): four numbers to a tick,
    None to a mass or a clear."""
    tag = frame[0]
    if tag == qc.TICK:
        return tuple(float(x) for x in controller.demand(*qc._tick(frame[1:])))
    if tag == qc.MASS:
        controller.set_mass(frame[1])
        return None
    if tag == qc.CLEAR:
        controller.clear()
        return None
    raise ValueError(f"unknown frame tag {tag}")
