"""Prototype for docs/performance.md (not used by the bench or the nodes): the real recorder, woken once per batch (sleep, then take all ready)."""
import sys
import time


def main():
    import auv_sil.recorder_node as rn
    from auv_plant.rosio import run_node

    class BatchRecorder(rn.RecorderNode):
        def run(self) -> int:
            print(f'READY recorder {len(self.topics)} topics', flush=True)
            spin = self.spinner.spin_once
            try:
                while not rn.stop_requested():
                    if spin(0.1):
                        time.sleep(0.005)  # let the keep-all histories fill; one wake-up per batch
                        while spin(0.0):
                            pass
                quiet_until = time.monotonic() + self.drain_s
                while time.monotonic() < quiet_until:
                    if spin(0.05):
                        quiet_until = time.monotonic() + self.drain_s
            finally:
                self.writer.close()
            total = sum(self.counts.values())
            print(f'CLOSED recorder messages={total} last_stamp_s={self.last_ns * 1e-9:.3f}', flush=True)
            return 0
    return run_node(BatchRecorder, None)
