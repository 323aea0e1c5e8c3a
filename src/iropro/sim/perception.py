"""Perfect perception for the simulated cell: the iropro/Segment service answered from the
simulator's ground truth (scripts/ground_truth_segmentation; perception:=ground_truth).

It stands where tabletop_segmentation stands, with the same service type, so the core calls
perception the same way whichever answers; only this node talks to the simulator. Objects come
with their true names and types (the core trusts them with ~trust_types) in `base`.
"""
from __future__ import annotations

import time

import rospy

from .. import msg as M
from .. import srv as S


def result_from_truth(landmarks, seconds: float = 0.0) -> "M.SegmentationResult":
    """A SegmentationResult holding the ground truth's objects (the table is not reported:
    the work cell's positions stand for it)."""
    res = M.SegmentationResult()
    objects = [lm for lm in landmarks if lm.kind == M.Landmark.KIND_OBJECT]
    res.status = M.SegmentationResult.OK if objects else M.SegmentationResult.NO_OBJECTS
    res.message = f"{len(objects)} objects (simulator ground truth)"
    res.objects = objects
    res.supported_by = [-1] * len(objects)
    res.seconds = seconds
    res.header.frame_id = "base"
    return res


class GroundTruthSegmentation:
    def __init__(self):
        self.truth_service = rospy.get_param("~ground_truth_service", "sim/get_ground_truth")
        self.pub = rospy.Publisher("~result", M.SegmentationResult, queue_size=1, latch=True)
        rospy.Service("~segment", S.Segment, self.segment)
        rospy.loginfo("ground_truth_segmentation: ~segment answers from %s",
                      rospy.resolve_name(self.truth_service))

    def segment(self, req):
        t0 = time.monotonic()
        res = M.SegmentationResult()
        try:
            rospy.wait_for_service(self.truth_service, timeout=max(req.timeout, 2.0))
            truth = rospy.ServiceProxy(self.truth_service, S.GetLandmarks)()
        except (rospy.ROSException, rospy.ServiceException) as exc:
            res.status = M.SegmentationResult.NO_CLOUD
            res.message = f"the simulator's ground truth is not available: {exc}"
            return S.SegmentResponse(res)
        res = result_from_truth(truth.landmarks.landmarks, time.monotonic() - t0)
        res.header.stamp = rospy.Time.now()
        self.pub.publish(res)
        return S.SegmentResponse(res)


def main():
    rospy.init_node("ground_truth_segmentation")
    GroundTruthSegmentation()
    rospy.spin()
