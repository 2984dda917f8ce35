"""Prototype for docs/performance.md: the four real nodes in ONE process, one thread, one wait set.

Fast DDS then delivers intra-process (no wake-ups, no transport). Usage:
``ONEPRO_NOCLOCK=0|1 tools/with-env.sh python bench/prototypes/one_process.py RATE_HZ DURATION_S [rec|norec]``
"""
import os, sys, time, pathlib, tempfile, yaml, json, resource
import rclpy
from auv_plant.dds_profile import use_bench_dds_profile
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerOptions
from auv_sil.runner import node_parameters, GraphOptions, claim_domain, graph_env
from auv_sil.scenario import Scenario

rate = float(sys.argv[1]); dur = float(sys.argv[2]); with_rec = sys.argv[3] == 'rec' if len(sys.argv) > 3 else True
work = pathlib.Path(tempfile.mkdtemp(prefix='onepro'))
from auv_sil.scenario import ModelTerms
s = Scenario(duration_s=dur, transient_s=min(50, dur / 2), control_rate_hz=rate, model_terms=ModelTerms.FULL if rate >= 200 else ModelTerms.PAPER)
params = node_parameters(s, bag_dir=work / 'bag', options=GraphOptions(progress_interval_s=0.0))
if not with_rec:
    params['plant']['required_subscribers'] = ['/auv/odom=1', '/auv/imu=1', '/auv/fins/state=1', '/clock=3']
    params['waves']['required_subscribers'] = ['/waves/wrench=2']
    params['controller']['required_subscribers'] = ['/auv/fins/cmd=1']
if os.environ.get('ONEPRO_NOCLOCK') == '1':
    for r in ('plant', 'waves', 'controller', 'recorder'):
        params[r]['use_sim_time'] = False
    params['plant']['required_subscribers'] = [e if not e.startswith('/clock') else ('/clock=1' if with_rec else '/clock=0')
                                               for e in params['plant']['required_subscribers']]
pf = work / 'params.yaml'
pf.write_text(yaml.safe_dump({k: {'ros__parameters': v} for k, v in
                              {'plant': params['plant'], 'waves': params['waves'], 'controller': params['controller'],
                               'recorder': params['recorder']}.items()}))

class MultiSpinner:
    def __init__(self, nodes):
        self.subs = [s for n in nodes for s in n.subscriptions]
        self.ws = _rclpy.WaitSet(len(self.subs), 0, 0, 0, 0, 0, nodes[0].context.handle)
        self.by = {s.handle.pointer: s for s in self.subs}
        self.info = {s.handle.pointer for n in nodes if n.get_name() == 'recorder' for s in n.subscriptions}
    def spin_once(self, timeout_sec):
        ws = self.ws; ws.clear_entities()
        for s in self.subs: ws.add_subscription(s.handle)
        ws.wait(int(timeout_sec * 1e9))
        n = 0
        for ptr in ws.get_ready_entities('subscription'):
            s = self.by[ptr]
            while True:
                t = s.handle.take_message(s.msg_type, s.raw)
                if t is None: break
                if s.handle.pointer in self.info: s.callback(t[0], t[1])
                else: s.callback(t[0])
                n += 1
        return n

with claim_domain(None) as dom:
    os.environ.update(graph_env(dom, False))
    use_bench_dds_profile()  # the nodes' DDS profile (auv_plant.dds_profile)
    rclpy.init(args=['--ros-args', '--params-file', str(pf)], signal_handler_options=SignalHandlerOptions.NO)
    from auv_plant.plant_node import PlantNode
    from auv_waves.wave_node import WaveNode
    from auv_controller.controller_node import ControllerNode
    apps = []
    if with_rec:
        from auv_sil.recorder_node import RecorderNode
        rec = RecorderNode(); apps.append(rec)
    waves = WaveNode(); ctrl = ControllerNode(); plant = PlantNode()
    apps += [waves, ctrl, plant]
    plant.spinner = MultiSpinner([a.node for a in apps])
    c0 = resource.getrusage(resource.RUSAGE_SELF); t0 = time.monotonic()
    plant.run()
    wall = time.monotonic() - t0; c1 = resource.getrusage(resource.RUSAGE_SELF)
    for _ in range(20): plant.spinner.spin_once(0.01)
    if with_rec:
        rec.writer.close()
        size = sum(f.stat().st_size for f in (work / 'bag').rglob('*') if f.is_file())
    else:
        size = 0
    steps = int(round(dur * rate))
    cpu = (c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime)
    print('RESULT', json.dumps({'rate': rate, 'dur': dur, 'rec': with_rec, 'wall_incl_match': wall, 'cpu_us_per_step': 1e6 * cpu / steps,
                                'ctrl_steps': ctrl.steps, 'wave_replies': waves.replies, 'bag_bytes': size,
                                'rec_counts': rec.writer.topic_counts() if with_rec else None}))
    rclpy.try_shutdown()
