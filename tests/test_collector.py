"""collector.paused: the cyclic collector off inside every pause, nested or threaded, and back as it was after."""
import gc
import threading
import weakref

import pytest

from lts2smv.collector import paused


@pytest.fixture(autouse=True)
def collector_on():
    gc.enable()
    yield
    gc.enable()


def test_off_inside_and_on_after():
    with paused():
        assert not gc.isenabled()
        with paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # the outer pause still holds
    assert gc.isenabled()


def test_on_again_after_an_error_inside():
    with pytest.raises(ValueError):
        with paused():
            raise ValueError("inside")
    assert gc.isenabled()


def test_a_collector_switched_off_before_stays_off():
    gc.disable()
    with paused():
        pass
    assert not gc.isenabled()


def test_overlapping_pauses_in_two_threads_end_with_the_last_one():
    first_in, second_in, first_out = threading.Event(), threading.Event(), threading.Event()
    seen = {}

    def first():
        with paused():
            first_in.set()
            second_in.wait(5)
        first_out.set()

    def second():
        first_in.wait(5)
        with paused():
            second_in.set()
            first_out.wait(5)
            seen["after the first ended"] = gc.isenabled()

    threads = [threading.Thread(target=first), threading.Thread(target=second)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    assert seen == {"after the first ended": False}
    assert gc.isenabled()


def test_cycles_made_while_paused_are_freed_once_it_ends():
    class Node:
        pass

    with paused():
        a, b = Node(), Node()
        a.other, b.other = b, a
        probe = weakref.ref(a)
        del a, b
        assert probe() is not None  # a cycle: only the collector frees it
    gc.collect()
    assert probe() is None


def test_the_walks_run_paused_in_a_build_and_in_both_shard_tasks(tmp_path, monkeypatch):
    """Each walk (plain, and hooked in the refined task) sees the collector off; it is on again after."""
    from lts2smv.abstraction.build import build_lts
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.refined_shards import run_refined_shard
    from lts2smv.abstraction.shard_files import read_shard, shard_name
    from lts2smv.abstraction.shards import plan_shards, run_shard, shard_job
    from lts2smv.abstraction.walk import RobotWalk
    from lts2smv.system import load_system
    from repo_paths import EXAMPLES

    seen = []
    real = RobotWalk.walk

    def recorded(self, *args, **kwargs):
        seen.append(gc.isenabled())
        return real(self, *args, **kwargs)

    monkeypatch.setattr(RobotWalk, "walk", recorded)
    build_lts(load_system(EXAMPLES / "lshape.json"))
    assert seen and not any(seen) and gc.isenabled()

    system = load_system(EXAMPLES / "lemma1_counterexample.json")
    plan = plan_shards(system, compute_events(system), 2)
    for i in range(len(plan.shards)):
        job = shard_job(system, plan, tmp_path, i)
        seen.clear()
        run_shard(job)
        assert seen and not any(seen) and gc.isenabled()
        if len(read_shard(tmp_path / shard_name(i), {})[0].unsure):
            seen.clear()
            run_refined_shard(job)
            assert seen and not any(seen) and gc.isenabled()


def test_what_a_pause_made_is_old_after_it_so_the_next_collection_skips_it():
    """The first young collection after a pause would traverse every object made in it (a second for a
    plain shard of (d), k = 4): they go to the oldest generation when the pause ends."""
    with paused():
        made = [[n] for n in range(1000)]
    young = gc.get_objects(generation=0)
    assert not any(obj is made for obj in young)
    assert any(obj is made for obj in gc.get_objects(generation=2))
    assert gc.isenabled()


def test_cycles_made_while_paused_are_still_collectable_in_the_oldest_generation():
    class Node:
        pass

    with paused():
        a = Node()
        a.me = a
        probe = weakref.ref(a)
        del a
    gc.collect(1)  # young and middle generations only: the cycle is old now
    assert probe() is not None
    gc.collect()
    assert probe() is None


def test_the_shard_tasks_of_four_robots_leave_no_cycle_of_the_project(tmp_path):
    """What a paused task makes goes to the oldest generation, where a cycle waits for a full collection:
    the plain and refined tasks (labels and covering searches of four robots included) must make none."""
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.refined_shards import run_refined_shard
    from lts2smv.abstraction.shard_files import read_shard, shard_name
    from lts2smv.abstraction.shards import plan_shards, run_shard, shard_job
    from lts2smv.system import load_system
    from repo_paths import EXAMPLES

    def ours(obj) -> bool:
        return (getattr(obj, "__module__", None) or type(obj).__module__ or "").startswith("lts2smv")

    system = load_system(EXAMPLES / "twisted_star4.json")
    plan = plan_shards(system, compute_events(system), 2)
    gc.collect()
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        refined = 0
        for i in range(len(plan.shards)):
            job = shard_job(system, plan, tmp_path, i)
            run_shard(job)
            if len(read_shard(tmp_path / shard_name(i), {})[0].unsure):
                run_refined_shard(job)
                refined += 1
        gc.collect()
        left = sorted({getattr(o, "__qualname__", type(o).__qualname__) for o in gc.garbage if ours(o)})
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
    assert refined  # the refined task ran, with its labels of unsure states
    assert left == []
