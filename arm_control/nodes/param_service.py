"""
A node's parameter services with the changes made off its executor, so that its loop goes on.

rclpy's services call `Node.set_parameters_atomically` in the executor's thread: the node's
checks and what a change rebuilds (a control law, its design) stop every other callback of the
node until they are done. Here `set_parameters` and `set_parameters_atomically` are coroutines
that make the same call in a worker thread of the node's and wait for it without holding the
executor, which goes on with the node's other callbacks (and answers the request once the call
is done). The calls run one at a time, in the order they came. What they call
(`ros_params.declare`'s checks, the node's on_change) runs in the worker thread, beside the
node's callbacks: the node takes the result over where its callbacks are safe from that
(`tracking.Tracker.switch`). A request that sets use_sim_time is the exception: rclpy's
TimeSource creates or destroys the node's /clock subscription on it, which only the executor's
thread may do (destroyed from the worker, it was found gone while the executor added it to
its wait set), so it is set in the executor's thread as rclpy would set it: alone if sent
with others to set_parameters (`ros2 param load`), with them (and their design) if sent to
set_parameters_atomically.

The worker shares the GIL with the executor: Python hands it from one thread to the other every
`SWITCH_INTERVAL` seconds (5 ms by default), which is set here so that a callback waits at most
about that long for it while a change is under way.
"""

import concurrent.futures
import sys

from rcl_interfaces.srv import SetParameters
from rclpy import parameter_service
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.qos import qos_profile_parameters
from rclpy.task import Future

SWITCH_INTERVAL = 1e-4      # s: the longest a callback waits for the GIL held by the worker


class ParameterService(parameter_service.ParameterService):
    """
    rclpy's parameter services, their set requests served off the executor (module docstring).

    Create the node with start_parameter_services=False, then this on it. The set services
    are in a callback group of their own: a request waiting for the worker holds its group
    until it is answered, and the node's default group must stay free for the other
    callbacks. Being one group, the requests are served one at a time.

    Parameters
    ----------
    node : rclpy.node.Node
        The node whose parameters are served.

    """

    def __init__(self, node):
        self._worker = concurrent.futures.ThreadPoolExecutor(
            max_workers=1, thread_name_prefix=f'{node.get_name()}_parameters')
        sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL))
        super().__init__(node)
        group = MutuallyExclusiveCallbackGroup()
        for srv in list(node.services):
            if srv.callback in (self._set_parameters_callback,
                                self._set_parameters_atomically_callback):
                node.destroy_service(srv)
                node.create_service(srv.srv_type, srv.srv_name, srv.callback,
                                    qos_profile=qos_profile_parameters, callback_group=group)

    async def _set_parameters_callback(self, request, response):
        """Set each parameter on its own, as rclpy does: use_sim_time apart from the others."""
        for parameter in request.parameters:
            one = await self._serve(super()._set_parameters_callback,
                                    SetParameters.Request(parameters=[parameter]),
                                    SetParameters.Response())
            response.results.extend(one.results)
        return response

    async def _set_parameters_atomically_callback(self, request, response):
        return await self._serve(super()._set_parameters_atomically_callback, request,
                                 response)

    async def _serve(self, call, request, response):
        """
        Give call(request, response), made in the worker.

        A request setting use_sim_time is served in the executor's thread (module docstring);
        no change is under way in the worker then, the requests being served one at a time.
        """
        if any(p.name == 'use_sim_time' for p in request.parameters):
            return call(request, response)
        return await self._off_executor(call, request, response)

    def _off_executor(self, call, request, response):
        """Run call(request, response) in the worker; a Future of its result that wakes it."""
        done = Future(executor=self._get_node().executor)
        done.add_done_callback(lambda _: None)     # scheduled on the executor: it wakes up

        def run():
            try:
                done.set_result(call(request, response))
            except Exception as err:    # raised where the request is awaited, as rclpy would
                done.set_exception(err)
        self._worker.submit(run)
        return done

    def shutdown(self):
        """Let a change under way finish; take no more."""
        self._worker.shutdown(wait=True)
