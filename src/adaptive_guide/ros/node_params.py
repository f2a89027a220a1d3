"""Load a node's typed parameters from its private namespace (or its YAML file)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TypeVar

import rospy

from adaptive_guide.params import ParamError, from_mapping, load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

T = TypeVar("T")


def default_config_path(node: str) -> Path:
    """config/<node>.yaml in the package."""
    return PACKAGE_ROOT / "config" / f"{node}.yaml"


def load_node_params(cls: type[T], node: str) -> T:
    """The node's parameters, validated; on any error log the key's full name and exit.

    The bringup loads config/<node>.yaml into the node's private namespace (rosparam). If that
    namespace is empty (a node started by hand), the YAML file is read directly; a private
    ``~config_file`` parameter overrides its path. Either way every key must be present.
    """
    ns = rospy.get_name()
    try:
        private = rospy.get_param("~", {})
        config_file = private.pop("config_file", None) if isinstance(private, dict) else None
        if config_file or not private:
            path = Path(config_file) if config_file else default_config_path(node)
            params = load_yaml(cls, path, namespace=ns, strict=True)
        else:
            params = from_mapping(cls, private, namespace=ns, strict=True)
    except ParamError as e:
        rospy.logfatal("%s: bad parameters: %s", ns, e)
        sys.stderr.write(f"{ns}: bad parameters: {e}\n")
        raise SystemExit(2) from e
    return params
