"""Start, spin and stop a node the same way for every executable."""

import os
import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from .. import config


def main(make_node, args=None):
    """
    Spin the node `make_node()` until Ctrl-C or shutdown; a bad parameter ends it with one line.

    Returns the exit status: 0, or 2 for a configuration error.
    """
    rclpy.init(args=args)
    node, status = None, 0
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():      # not the Ctrl-C race: the signal shut the context down mid-take
            raise
    except config.ConfigError as err:
        print(f'{os.path.basename(sys.argv[0])}: error: {err}', file=sys.stderr)
        status = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
