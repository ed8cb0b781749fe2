"""
rosbag2 bags: writing what the recorder receives, reading a run back, repairing a cut bag.

Layer 6: imports the layers below. `bag_writer` writes MCAP bags, `bag_reader` reads the run a
bag holds (its reference rebuilt by the controller's own `runtime.tracking`), `reindex` repairs
a bag whose recorder was killed.
"""
