"""Start, spin and stop a node the same way for every executable."""

import os
import re
import sys
import time

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException

from .. import config


def main(make_node, args=None):
    """
    Spin the node `make_node()` until Ctrl-C or shutdown; a bad parameter ends it with one line.

    Returns the exit status: 0, or 2 for a configuration error.
    """
    name = os.path.basename(sys.argv[0])
    try:
        rclpy.init(args=args)
    except RCLError as err:     # e.g. a params file that is missing or not YAML
        reason = re.sub(r',? at /\S+', '', ' '.join(str(err).split()))
        print(f'{name}: error: {reason}', file=sys.stderr)
        return 2
    node, status = None, 0
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # Ctrl-C can land while the executor takes a message: the take fails as the signal
        # shuts the context down, a moment before rclpy.ok() says so. Anything else is raised.
        end = time.monotonic() + 0.5
        while rclpy.ok() and time.monotonic() < end:
            time.sleep(0.01)
        if rclpy.ok():
            raise
    except config.ConfigError as err:
        print(f'{name}: error: {err}', file=sys.stderr)
        status = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
