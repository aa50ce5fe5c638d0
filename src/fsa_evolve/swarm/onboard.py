"""On-line, on-board evolution in a simulated Jasmine swarm: every robot runs its own phenome,
measures its own fitness, mutates itself every 15 s and, on meeting another robot, the less
fit becomes a clone of the fitter over a 500 byte/s IR link. No central instance.

Each robot keeps only what a Jasmine could in the 700 bytes of RAM its evolution has (the
phenome itself lives in the 512 bytes of non-volatile memory): ``RAM_FIXED`` always; the
condition evaluator's stack, ``EVAL_FRAME`` bytes for each level of the running phenome's
deepest condition, while it runs; the receive buffer (the whole incoming phenome) while a
link is open, with the automaton still running; during a mutation, which happens between
ticks, the mutant's bytes and ``MUTATION_SCRATCH`` (plus, with the plausibility check, its
state and the mutant's evaluation stack). ``ram_need`` is that sum; the run fails if any
robot ever needs more than ``ram_limit`` bytes. Choices the paper leaves
open, made here: a mutation (or a clone) restarts the automaton in q0; a clone takes the
fitness it was chosen for; robots defer a mutation while a link is open (RAM holds one
buffer); a pair that has met must drift out of range before it links again; a robot with more
than ``crowd_limit`` others in IR range cannot open a link (the paper's communication trouble
in clusters).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Callable, Sequence

import numpy as np

from fsa_evolve.errors import FsaEvolveError
from fsa_evolve.streams import Stream, make_rng, seed_sequence
from fsa_evolve.swarm.arena import OBSTACLE_ARENA, Arena, ArenaConfig, random_poses
from fsa_evolve.swarm.automaton import FALSE, REDUCTIONS, CompiledAutomaton, Instruction, MooreAutomaton, compile_automaton, depth
from fsa_evolve.swarm.mutation import MutationConfig, mutate
from fsa_evolve.swarm.phenome import compiled_phenome, decode_cached, encode

RAM_FIXED = {"fitness": 2, "current state offset": 2, "mutation timer": 2, "fitness timer": 2,
             "link partner": 1, "link role": 1, "bytes received": 2, "partner fitness": 2, "random state": 4,
             "sensor values h1..h6": 6, "instruction and parameter": 2, "transition cursor": 2}
EVAL_FRAME = 6  # a level of the recursive condition evaluator: return address, phenome pointer, operator, left value
MUTATION_SCRATCH = {"site: state offset": 2, "transition index": 1, "condition path": 4, "random draws": 2}
VIRTUAL_CHECK_RAM = 4  # state offset and tick counter of the plausibility check
MOVE = int(Instruction.MOVE)


class SwarmError(FsaEvolveError):
    """A swarm run broke a hardware limit (RAM)."""


@dataclass(frozen=True)
class SwarmConfig:
    robots: int = 20
    minutes: float = 25.0
    arena: ArenaConfig = ArenaConfig()
    mutation_period: float = 15.0
    halving_period: float = 30.0
    halving: str = "intent"  # "intent": once each 30 s; "literal": every call while time_in_s % 30 == 0
    comm_range: tuple[float, float] = (0.02, 0.10)  # centre distance of an IR link, m
    link_rate: float = 500.0  # bytes/s
    link_header: int = 3  # the length before the phenome and the fitness after it
    crowd_limit: int = 3
    reduction: str = "none"
    plausibility_tries: int = 10
    ram_limit: int = 700
    mutation: MutationConfig = field(default_factory=MutationConfig)
    sample_period: float = 1.0
    cluster_window: float = 30.0
    cluster_motion: float = 0.01
    cluster_contacts: int = 2

    @property
    def ticks(self) -> int:
        return int(round(self.minutes * 60.0 / self.arena.tick))


# --- fitness ------------------------------------------------------------------------------------


def calc_fitness_coll_avoid(fitness: np.ndarray, last_instruction: np.ndarray, sensors: np.ndarray,
                            t_before: float, t_after: float, config: SwarmConfig) -> np.ndarray:
    """CalcFitness_CollAvoid for every robot: +2, -1 unless the last action was MOVE, -1 if any
    sensor reads above 100; then the halving (C's integer division, towards zero)."""
    f = fitness + 2 - (last_instruction != MOVE) - (sensors.max(axis=1) > 100)
    period = config.halving_period
    if config.halving == "literal":
        halve = int(t_after) % int(period) == 0
    else:
        halve = math.floor(t_after / period + 1e-9) > math.floor(t_before / period + 1e-9)
    if halve:
        f = np.where(f >= 0, f // 2, -((-f) // 2))
    return f


# --- one control tick ----------------------------------------------------------------------------
# The firmware's main loop, shared by the simulated swarm, the simulated base station and the
# ROS bridge's shadow evaluator: act on the current state; after the move, score the tick with
# what the sensors read, then step each automaton on those readings.


def actions(compiled: Sequence[CompiledAutomaton], states: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Each robot's instruction and parameter in its automaton's current state."""
    return (np.array([c.instructions[s] for c, s in zip(compiled, states)]),
            np.array([c.params[s] for c, s in zip(compiled, states)]))


def after_move(compiled: Sequence[CompiledAutomaton], states: Sequence[int], fitness: np.ndarray,
               instructions: np.ndarray, sensors: np.ndarray, t_before: float, t_after: float,
               config: SwarmConfig) -> tuple[np.ndarray, list[int]]:
    """The rest of a tick that executed ``instructions`` from time ``t_before`` to ``t_after``
    (seconds since the robots started): the fitness (``calc_fitness_coll_avoid``) and the
    automata's next states, from what the sensors now read (one row per robot)."""
    fitness = calc_fitness_coll_avoid(fitness, instructions, sensors, t_before, t_after, config)
    return fitness, [c.step[s](h) for c, s, h in zip(compiled, states, sensors.tolist())]


class ShadowEvaluator:
    """One automaton per robot driven by that robot's real sensor readings, scored by the
    swarm's own tick (``after_move``) on the wall-clock time since the tick its first reading
    ended (what a robot of the simulated swarm earns given the same readings at the same times)."""

    def __init__(self, automaton: MooreAutomaton) -> None:
        self.automaton = automaton
        self.compiled = compile_automaton(automaton)
        self.config = SwarmConfig()
        self.state: dict[int, int] = {}
        self.fitness: dict[int, int] = {}
        self.first: dict[int, float] = {}
        self.last: dict[int, float] = {}

    def step(self, robot: int, sensors: list[int], now: float) -> tuple[int, int, int, int]:
        q = self.state.get(robot, 0)
        instruction, param = self.compiled.instructions[q], self.compiled.params[q]
        start = self.first.setdefault(robot, now - self.config.arena.tick)  # the first reading ends a tick
        before, after = self.last.get(robot, start) - start, now - start
        fitness, (self.state[robot],) = after_move([self.compiled], [q], np.array([self.fitness.get(robot, 0)]),
                                                   np.array([instruction]), np.array([sensors]), before, after,
                                                   self.config)
        f = int(fitness[0])
        self.fitness[robot], self.last[robot] = f, now
        return self.automaton.states[q].id, instruction, param, f


# --- plausibility (the paper's proposed search-space reduction) ----------------------------------


def move_reachable(a: MooreAutomaton) -> bool:
    """Some MOVE state can be reached from q0 along transitions that are not plainly false."""
    seen, todo = {a.states[0].id}, [a.states[0].id]
    while todo:
        s = a.state(todo.pop())
        if s.instruction == Instruction.MOVE:
            return True
        for t in s.transitions:
            if t.condition != FALSE and t.target not in seen:
                seen.add(t.target)
                todo.append(t.target)
    return False


VIRTUAL_TICKS = 10


def virtual_check(data: bytes) -> bool:
    """A robot can run this on board: its automaton, fed 10 ticks of free space, moves in at
    least half of them; fed 10 ticks of an obstacle touching its front, it moves forward in at
    most half of them."""
    c = compiled_phenome(data)

    def moves(h: list[int]) -> int:
        q, n = 0, 0
        for _ in range(VIRTUAL_TICKS):
            n += c.instructions[q] == Instruction.MOVE
            q = c.step[q](h)
        return n

    return moves([0] * 6) >= VIRTUAL_TICKS // 2 and moves([200, 0, 0, 0, 0, 0]) <= VIRTUAL_TICKS // 2


def plausible(a: MooreAutomaton) -> bool:
    return move_reachable(a) and virtual_check(encode(a))


# --- the run ------------------------------------------------------------------------------------


@dataclass
class _Link:
    sender: int
    receiver: int
    payload: bytes
    total: int
    sent: float = 0.0


@dataclass
class SwarmRun:
    """What a run leaves: samples every ``sample_period`` (arrays of shape (samples, robots))
    and end-of-run facts. ``counts`` are events over the run, except ``instructions_as_idle``:
    robot-samples (one a second) spent on an instruction outside 1..5."""

    config: SwarmConfig
    seed: int
    run: int
    times: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    fitness: np.ndarray
    size: np.ndarray
    instruction: np.ndarray
    clustered: np.ndarray
    phenomes: list[bytes]
    counts: dict[str, int]
    peak_ram: np.ndarray
    snapshots: dict[float, np.ndarray]  # minute -> poses (robots x 3)
    # For animations: per sample, whether each robot touches something, the automaton it runs
    # (an index into ``automata``, in order of first appearance) and the links open (sender, receiver).
    touching: np.ndarray | None = None
    automaton: np.ndarray | None = None
    automata: list[bytes] = field(default_factory=list)
    links: list[np.ndarray] = field(default_factory=list)

    def end_facts(self, ca_starts: int = 3) -> dict[str, Any]:
        clustered = self.clustered[-1]
        fitness = self.fitness[-1]
        free = ~clustered
        ca = np.array([collision_avoidance(p, seed=self.seed, starts=ca_starts)["passed"] for p in self.phenomes])
        n_free = int(free.sum())
        return {
            "seed": self.seed, "run": self.run, "robots": len(clustered),
            "clustered": float(clustered.mean()),
            "unclustered": n_free,
            "unclustered_positive_fitness": float((fitness[free] > 0).mean()) if n_free else 0.0,
            "collision_avoidance": float(ca[free].mean()) if n_free else 0.0,
            "collision_avoidance_all": float(ca.mean()),
            "positive_fitness_all": float((fitness > 0).mean()),
            "mean_fitness": float(fitness.mean()),
            "mean_fitness_unclustered": float(fitness[free].mean()) if n_free else 0.0,
            "distinct_phenomes": len(set(self.phenomes)),
            "mean_phenome_bytes": float(np.mean([len(p) for p in self.phenomes])),
            "peak_ram": int(self.peak_ram.max()),
            **self.counts,
        }


@lru_cache(maxsize=4096)
def eval_stack(data: bytes) -> int:
    """Bytes of evaluator stack the phenome's deepest condition needs: a frame for the
    condition and one for each AND/OR level below it; none for a phenome without transitions."""
    levels = [depth(t.condition) + 1 for s in decode_cached(data).states for t in s.transitions]
    return EVAL_FRAME * max(levels, default=0)


def ram_need(running: bytes, *, receiving: bytes | None = None, mutant: bytes | None = None,
             plausibility: bool = False) -> int:
    """The RAM a robot holds at once: running ``running`` (and receiving ``receiving`` over a
    link meanwhile), or, between ticks, building ``mutant``."""
    need = sum(RAM_FIXED.values())
    if mutant is not None:
        need += len(mutant) + sum(MUTATION_SCRATCH.values())
        if plausibility:
            need += VIRTUAL_CHECK_RAM + eval_stack(mutant)
        return need
    return need + eval_stack(running) + (len(receiving) if receiving is not None else 0)


def run_swarm(start: bytes | Sequence[bytes], config: SwarmConfig, seed: int, run: int = 0,
              progress: Callable[[int, int], None] | None = None,
              snapshot_minutes: tuple[float, ...] = (), evolve: bool = True,
              key: tuple[int, ...] | None = None, poses: np.ndarray | None = None,
              neighbours: str = "auto", kernels: str = "compiled") -> SwarmRun:
    """One on-line, on-board evolution run from every robot holding ``start`` (or robot i
    holding ``start[i]``), at random poses unless ``poses`` (robots x 3) are given; with
    ``evolve=False`` the robots only run their automata (no mutation, no links). Randomness:
    the SeedSequence ``(seed, key)``, key ``(Stream.SWARM, run)`` unless given.
    ``neighbours`` and ``kernels``: how the arena finds neighbours and computes (``Arena``; the
    run is the same either way)."""
    swarm = Swarm(start, config, seed, run, snapshot_minutes=snapshot_minutes, key=key, poses=poses,
                  neighbours=neighbours, kernels=kernels)
    for k in range(1, config.ticks + 1):
        swarm.tick(k, evolve=evolve)
        if progress is not None and k % 750 == 0:
            progress(k, config.ticks)
    return swarm.result()


class Swarm:
    """A swarm in its arena, run tick by tick: each tick moves and senses, steps every
    automaton, then (when evolving) runs the links and the robots' mutations, and samples."""

    def __init__(self, start: bytes | Sequence[bytes], config: SwarmConfig, seed: int, run: int = 0, *,
                 snapshot_minutes: tuple[float, ...] = (), key: tuple[int, ...] | None = None,
                 poses: np.ndarray | None = None, neighbours: str = "auto", kernels: str = "compiled") -> None:
        if config.reduction not in REDUCTIONS:
            raise ValueError(f"reduction {config.reduction!r} is not one of {REDUCTIONS}")
        self.config, self.seed, self.run = config, seed, run
        root = seed_sequence(seed, *(key if key is not None else (Stream.SWARM, run)))
        world_seq, robots_seq = root.spawn(2)
        world_rng = make_rng(world_seq)
        self.robot_rng = [make_rng(s) for s in robots_seq.spawn(config.robots)]
        n = self.n = config.robots
        self.arena = Arena(config.arena, random_poses(config.arena, n, world_rng) if poses is None else poses,
                           world_rng, keep=config.comm_range[1], neighbours=neighbours, kernels=kernels)
        self.phenome = [start] * n if isinstance(start, bytes) else list(start)
        if len(self.phenome) != n:
            raise ValueError(f"{len(self.phenome)} start phenomes for {n} robots")
        self.compiled = [compiled_phenome(p) for p in self.phenome]
        self.q = [0] * n
        self.fitness = np.zeros(n, dtype=np.int64)
        self.next_mutation = config.mutation_period * np.array([r.random() for r in self.robot_rng]) + 1e-9
        self.link_of: list[_Link | None] = [None] * n
        self.links: list[_Link] = []
        self.partner = np.full(n, -1, dtype=np.int64)  # the last robot each linked with, while they stay in range
        self.peak_ram = np.array([ram_need(p) for p in self.phenome])
        self.counts = {"mutations": 0, "mutations_not_applied": 0, "mutations_rejected": 0, "links": 0,
                       "clones": 0, "links_broken": 0, "links_without_transfer": 0, "instructions_as_idle": 0}
        self.every = max(1, int(round(config.sample_period / config.arena.tick)))
        self.window = int(round(config.cluster_window / config.sample_period))
        self.samples = config.ticks // self.every + 1
        self.rec = {k: np.zeros((self.samples, n)) for k in ("x", "y", "theta")}
        self.rec_fit = np.zeros((self.samples, n), dtype=np.int64)
        self.rec_size = np.zeros((self.samples, n), dtype=np.int64)
        self.rec_instr = np.zeros((self.samples, n), dtype=np.int64)
        self.rec_clu = np.zeros((self.samples, n), dtype=bool)
        self.rec_touch = np.zeros((self.samples, n), dtype=bool)
        self.rec_automaton = np.zeros((self.samples, n), dtype=np.int32)
        self.automata: dict[bytes, int] = {}
        self.rec_links: list[np.ndarray] = [np.zeros((0, 2), dtype=np.int32)] * self.samples
        self.snapshots: dict[float, np.ndarray] = {}
        self.snap_ticks = {int(round(m * 60 / config.arena.tick)): m for m in snapshot_minutes}
        self.known = set(int(i) for i in Instruction)
        for i in range(n):
            self._need_ram(i, int(self.peak_ram[i]), 0.0)
        self.instr, self.param = actions(self.compiled, self.q)
        self.arena.update_contacts()
        self._record(0)
        if 0 in self.snap_ticks:
            self.snapshots[self.snap_ticks[0]] = self.arena.pose

    # --- one tick, phase by phase ---

    def tick(self, k: int, *, evolve: bool = True) -> None:
        tick = self.config.arena.tick
        t_before, t = (k - 1) * tick, k * tick
        self._move_and_sense(t_before, t)
        if evolve:
            self._run_links(t)
            self._meet(t)
            self._mutate_due(t)
        self.instr, self.param = actions(self.compiled, self.q)
        if k % self.every == 0:
            self._record(k // self.every)
            self.counts["instructions_as_idle"] += int(sum(v not in self.known for v in self.instr.tolist()))
        if k in self.snap_ticks:
            self.snapshots[self.snap_ticks[k]] = self.arena.pose

    def _move_and_sense(self, t_before: float, t: float) -> None:
        """The arena moves every robot by its instruction; each senses, earns fitness and steps
        its automaton."""
        self.arena.step(self.instr, self.param)
        self.fitness, self.q = after_move(self.compiled, self.q, self.fitness, self.instr, self.arena.sense(),
                                          t_before, t, self.config)

    def _run_links(self, t: float) -> None:
        """Open links send on; one out of range breaks; a finished one installs the clone."""
        config, counts = self.config, self.counts
        if not self.links:
            return
        apart = self.arena.distances(np.array([k.sender for k in self.links]),
                                     np.array([k.receiver for k in self.links])) > config.comm_range[1]
        for link, broken in zip(list(self.links), apart.tolist()):
            i, j = link.sender, link.receiver
            if broken:
                counts["links_broken"] += 1
                self.link_of[i] = self.link_of[j] = None
                self.links.remove(link)
                continue
            link.sent += config.link_rate * config.arena.tick
            if link.sent >= link.total:
                self._install(j, link.payload, t)
                self.fitness[j] = self.fitness[i]  # the fitness travels last, so it is the sender's current one
                counts["clones"] += 1
                self.link_of[i] = self.link_of[j] = None
                self.links.remove(link)

    def _meet(self, t: float) -> None:
        """Robots newly in range open a link: the fitter sends its phenome to the other."""
        from fsa_evolve.swarm.kernels import meetings  # numba, loaded by the first meeting

        config, arena = self.config, self.arena
        a, b, crowd = meetings(arena.x, arena.y, *arena.close, *config.comm_range, self.partner)
        if not len(a):
            return
        fitness, phenome, link_of, partner = self.fitness, self.phenome, self.link_of, self.partner
        for i, j in zip(a.tolist(), b.tolist()):
            if link_of[i] or link_of[j] or partner[i] == j or crowd[i] > config.crowd_limit \
                    or crowd[j] > config.crowd_limit:
                continue
            partner[i], partner[j] = j, i
            self.counts["links"] += 1
            if fitness[i] == fitness[j] or phenome[i] == phenome[j]:
                self.counts["links_without_transfer"] += 1
                continue
            s, r = (i, j) if fitness[i] > fitness[j] else (j, i)
            link = _Link(s, r, phenome[s], len(phenome[s]) + config.link_header)
            link_of[s] = link_of[r] = link
            self.links.append(link)
            self._need_ram(r, ram_need(phenome[r], receiving=link.payload), t)

    def _mutate_due(self, t: float) -> None:
        """On-board mutation of the robots whose time has come, deferred while a link is open."""
        for i in np.flatnonzero(self.next_mutation <= t).tolist():
            if self.link_of[i] is not None:
                continue
            self.next_mutation[i] += self.config.mutation_period
            self._mutate_robot(i, t)

    # --- a robot's own events ---

    def _mutate_robot(self, i: int, t: float) -> None:
        config, counts = self.config, self.counts
        a = decode_cached(self.phenome[i])
        tries = config.plausibility_tries if config.reduction == "plausibility" else 1
        for _ in range(tries):
            mutant, _, applied = mutate(a, rng=self.robot_rng[i], config=config.mutation)
            if not applied:
                counts["mutations_not_applied"] += 1
                continue
            data = encode(mutant)
            self._need_ram(i, ram_need(self.phenome[i], mutant=data, plausibility=tries > 1), t)
            if config.reduction == "plausibility" and not plausible(mutant):
                counts["mutations_rejected"] += 1
                continue
            self._install(i, data, t)
            counts["mutations"] += 1
            return

    def _install(self, i: int, data: bytes, t: float) -> None:
        self.phenome[i] = data
        self.compiled[i] = compiled_phenome(data)
        self.q[i] = 0
        self._need_ram(i, ram_need(data), t)

    def _need_ram(self, i: int, need: int, t: float) -> None:
        self.peak_ram[i] = max(self.peak_ram[i], need)
        if self.peak_ram[i] > self.config.ram_limit:
            raise SwarmError(f"robot {i} needed {int(self.peak_ram[i])} bytes of RAM at t = {t:.1f} s; "
                             f"a Jasmine has {self.config.ram_limit} for evolution")

    # --- what the run leaves ---

    def _record(self, s: int) -> None:
        arena, rec = self.arena, self.rec
        rec["x"][s], rec["y"][s], rec["theta"][s] = arena.x, arena.y, arena.theta
        self.rec_fit[s] = self.fitness
        self.rec_size[s] = [len(p) for p in self.phenome]
        self.rec_instr[s] = self.instr
        self.rec_touch[s] = arena.contacts > 0
        self.rec_automaton[s] = [self.automata.setdefault(p, len(self.automata)) for p in self.phenome]
        if self.links:
            self.rec_links[s] = np.array([(k.sender, k.receiver) for k in self.links], dtype=np.int32)
        w = self.window
        if s >= w:
            still = np.hypot(arena.x - rec["x"][s - w], arena.y - rec["y"][s - w]) < self.config.cluster_motion
            self.rec_clu[s] = still & (arena.contacts >= self.config.cluster_contacts)

    def result(self) -> SwarmRun:
        times = np.arange(self.samples) * self.every * self.config.arena.tick
        return SwarmRun(self.config, self.seed, self.run, times, self.rec["x"], self.rec["y"], self.rec["theta"],
                        self.rec_fit, self.rec_size, self.rec_instr, self.rec_clu, list(self.phenome), self.counts,
                        self.peak_ram, self.snapshots, self.rec_touch, self.rec_automaton, list(self.automata),
                        self.rec_links)


# --- the collision-avoidance test ------------------------------------------------------------------

CA_SECONDS = 60.0
CA_MOVING = 0.5  # moves (at least 2 cm/s) in at least half of the ticks ...
CA_TOUCHING = 0.05  # ... and touches a wall, a pillar or a body in at most 5 % of them
CA_SPEED = 0.02


@lru_cache(maxsize=8192)
def collision_avoidance(data: bytes, seed: int = 0, starts: int = 3,
                        arena: ArenaConfig = OBSTACLE_ARENA) -> dict[str, Any]:
    """One robot's automaton alone for 60 s in an arena with pillars, from ``starts`` poses:
    the fractions of ticks it moved and touched something, and whether it passes."""
    c = compiled_phenome(data)
    ticks = int(round(CA_SECONDS / arena.tick))
    moving = touching = 0
    for start in range(starts):
        rng = make_rng(seed, Stream.SWARM_TEST, start)
        world = Arena(arena, random_poses(arena, 1, rng), rng)
        q = 0
        for _ in range(ticks):
            moved = world.step(np.array([c.instructions[q]]), np.array([c.params[q]]))
            moving += moved[0] >= CA_SPEED * arena.tick
            touching += world.contacts[0] > 0
            q = c.step[q](world.sense()[0].tolist())
    total = ticks * starts
    result = {"moving": moving / total, "touching": touching / total}
    result["passed"] = result["moving"] >= CA_MOVING and result["touching"] <= CA_TOUCHING
    return result

