#!/usr/bin/env bash
# CLI smoke and error-path tests. Usage: cli_test.sh SPA_CLI CASE
# Each case runs spa-cli in a fresh temporary directory and checks exit code, message and files.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cli="$1"
case_name="$2"

. "$here/test_lib.sh"
enter_scratch
no_files() { [ -z "$(ls -A "$work")" ] || fail "files were written: $(ls -A "$work")"; }

case "$case_name" in
  evaluate_apf)
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 50 --threads 2 --out ev
    [ -s ev/metrics.json ] || fail "no metrics.json"
    [ "$(wc -l < ev/episodes.csv)" -eq 51 ] || fail "episodes.csv should have 51 lines"
    # the same evaluation with one thread is byte-identical
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 50 --threads 1 --out ev1
    cmp ev/episodes.csv ev1/episodes.csv || fail "1 and 2 threads differ"
    # refusing to overwrite, then --force
    expect 2 "already exists" "$cli" evaluate --policy apf --episodes 5 --out ev
    [ "$(wc -l < ev/episodes.csv)" -eq 51 ] || fail "episodes.csv was overwritten"
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 5 --out ev --force
    ;;
  config_defaults)
    expect 0 '"env"' "$cli" config --print-defaults
    "$cli" config --print-defaults > d.json || fail "print-defaults failed"
    expect 0 '"num_agents": 3' "$cli" config --config d.json
    expect 0 '"num_obstacles": 4' "$cli" config --config d.json --set env.num_obstacles=4
    # the defaults' two deviations from SPEC (the units reading; the paper's magnitude and angle
    # as |F| and a direction vector), and the preset that restores SPEC as written
    grep -q '"proximity_unit": "units"' d.json && grep -q '"action_mode": "polar_vector"' d.json &&
      grep -q '"angle_component": "auto"' d.json || fail "the defaults are not units + polar_vector actions"
    "$cli" config --preset literal > lit.json || fail "--preset literal failed"
    grep -q '"proximity_unit": "px"' lit.json && grep -q '"proximity_penalty": "every_step"' lit.json &&
      grep -q '"action_mode": "polar"' lit.json && grep -q '"angle_component": "auto"' lit.json ||
      fail "--preset literal is not SPEC 2 and 5 as written"
    # the preset comes first: --set still overrides it
    expect 0 '"proximity_unit": "units"' "$cli" config --preset literal --set env.proximity_unit=units
    expect 2 "invalid --preset = paper2: expected literal" "$cli" config --preset paper2
    ;;
  bad_episodes)
    expect 2 "episodes" "$cli" evaluate --policy apf --episodes 0
    no_files ;;
  bad_unknown_key)
    echo '{"env": {"num_agentz": 3}}' > bad.json
    expect 2 "env.num_agentz" "$cli" evaluate --policy apf --config bad.json --episodes 5 --out o
    [ ! -e o ] || fail "output directory was created" ;;
  bad_negative_radius)
    expect 2 "env.agent_radius" "$cli" evaluate --policy apf --set env.agent_radius=-1 --episodes 5 --out o
    [ ! -e o ] || fail "output directory was created" ;;
  bad_missing_file)
    expect 2 "nope.json" "$cli" evaluate --policy apf --config nope.json --out o
    [ ! -e o ] || fail "output directory was created" ;;
  bad_set_key)
    expect 2 "env.nope" "$cli" evaluate --policy apf --set env.nope=1 --out o
    [ ! -e o ] || fail "output directory was created" ;;
  evaluate_baselines)
    # the reference policies bound the reward: standing still earns exactly 100 x -1/36
    expect 0 "reward +-2.7778" "$cli" evaluate --policy still --episodes 40 --out still
    grep -q '"policy": "still"' still/metrics.json || fail "metrics.json does not name the policy"
    expect 0 "collision_rate" "$cli" evaluate --policy crash --episodes 40 --out crash
    ;;
  priors)
    # the other flocking controllers evaluate, and are SPA-MARL's and BC's mu with --prior
    expect 0 "policy boids" "$cli" evaluate --policy boids --episodes 30 --out boids
    expect 0 "policy olfati-saber" "$cli" evaluate --policy olfati-saber --episodes 30 --out os
    grep -q '"policy": "olfati-saber"' os/metrics.json || fail "metrics.json does not name the policy"
    small=(--episodes 6 --runs-dir runs --set learner.warmup_transitions=100 --set train.eval_every=3
           --set train.eval_episodes=4 --set train.bc_episodes=4 --set train.bc_iterations=50)
    expect 0 "prior boids" "$cli" train --algo spa-marl --prior boids --name sb "${small[@]}"
    grep -q '"prior": "boids"' runs/sb/config.json || fail "config.json lacks the prior"
    expect 0 "prior olfati-saber" "$cli" train --algo bc --prior olfati-saber --name bo "${small[@]}"
    # the prior changes what is learnt: different mu, different first evaluation
    expect 0 "done" "$cli" train --algo bc --name ba "${small[@]}"
    cmp -s runs/bo/metrics/eval.csv runs/ba/metrics/eval.csv && fail "bc under olfati-saber equals bc under apf"
    expect 2 "train.prior" "$cli" train --algo spa-marl --prior dqn --name bad --runs-dir runs
    [ ! -e runs/bad ] || fail "a run directory was created for a bad prior"
    expect 2 "boids.w_seek" "$cli" evaluate --policy boids --set boids.w_seek=-1 --out bad
    ;;
  more_agents)
    # env.num_agents alone: the spawn disc, d_arr and th_f follow n; config.json records them
    expect 0 '"spawn_radius": "auto"' "$cli" config --print-defaults
    expect 0 '"arrival_distance": 12.0' "$cli" config --set env.num_agents=12
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 30 --set env.num_agents=12 --out e12
    grep -q '"flock_threshold": 6.0' e12/metrics.json || fail "metrics.json lacks th_f = 6 for n = 12"
    expect 0 "done" "$cli" train --algo spa-marl --episodes 3 --set env.num_agents=6 --name r6 --runs-dir runs \
      --set learner.warmup_transitions=100 --set train.eval_every=3 --set train.eval_episodes=3
    grep -q '"spawn_radius": 3.0' runs/r6/config.json || fail "config.json lacks the spawn radius of n = 6"
    expect 0 "success_rate" "$cli" evaluate --run runs/r6 --episodes 5
    # a number still overrides the rule
    expect 0 '"flock_threshold": 2.5' "$cli" config --set env.num_agents=12 --set env.flock_threshold=2.5
    # an agent set the spawn cannot draw is a usage error naming the fields; nothing is written
    expect 2 "env.num_agents = 12 with env.spawn_radius = 1.5" "$cli" train --algo spa-marl \
      --set env.num_agents=12 --set env.spawn_radius=1.5 --name bad --runs-dir runs
    [ ! -e runs/bad ] || fail "a run directory was created for an infeasible spawn"
    # past 24 agents the arena grows like sqrt(n / 24): n = 48 runs end to end; kept on the
    # paper's linear rules, 40 agents do not fit the map
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 20 --set env.num_agents=48 \
      --set env.neighbours=4 --out e48
    grep -q '"map_size": 50.91168824543' e48/metrics.json || fail "the map did not grow at n = 48"
    expect 2 "env.spawn_radius" "$cli" evaluate --policy apf --set env.num_agents=40 \
      --set env.area_scaling_from=40 --out o
    [ ! -e o ] || fail "output directory was created"
    expect 2 'env.spawn_radius = "wide"' "$cli" evaluate --policy apf --set env.spawn_radius=wide --out o
    ;;
  neighbours_budget)
    # env.neighbours: a size-free observation, any n; train.env_steps / --env-steps: a budget in
    # env steps that ends on an episode's end
    expect 0 '"neighbours": 0' "$cli" config --print-defaults
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 20 --set env.num_agents=6 \
      --set env.neighbours=4 --out e6
    expect 0 "done" "$cli" train --algo spa-marl --episodes 50 --env-steps 120 --name es --runs-dir runs \
      --set env.neighbours=2 --set learner.warmup_transitions=60 --set train.eval_every=0
    steps="$(grep -o '"env_steps": [0-9]*' runs/es/results.json | head -n 1 | grep -o '[0-9]*$')"
    rows="$(($(wc -l < runs/es/metrics/train.csv) - 1))"
    [ "$steps" -ge 120 ] && [ "$rows" -lt 50 ] || fail "--env-steps 120 ended at $rows episodes, $steps steps"
    grep -q '"env_steps": 120' runs/es/config.json || fail "config.json lacks train.env_steps"
    # the budget may grow on a resume, as --episodes may
    expect 0 "done" "$cli" train --resume runs/es --env-steps 200
    steps="$(grep -o '"env_steps": [0-9]*' runs/es/results.json | head -n 1 | grep -o '[0-9]*$')"
    [ "$steps" -ge 200 ] || fail "the resumed run stopped at $steps steps"
    expect 2 "env-steps" "$cli" train --algo maddpg --env-steps 0 --name bad --runs-dir runs
    expect 2 "env.neighbours" "$cli" train --algo maddpg --set env.neighbours=-2 --name bad --runs-dir runs
    [ ! -e runs/bad ] || fail "a refused run wrote its directory"
    ;;
  set_network)
    # learner.network = set: one shared actor and a set critic over the k nearest; a run at one
    # n evaluates and starts runs at another; a resume is exact; mismatches refused, nothing written
    small=(--set env.neighbours=2 --set learner.network=set --set learner.warmup_transitions=60
           --set train.eval_every=10 --set train.eval_episodes=3 --set train.save_every=10)
    expect 0 "done" "$cli" train --algo spa-marl --episodes 20 --name whole --runs-dir runs \
      --set env.num_agents=4 "${small[@]}"
    grep -q '"network": "set"' runs/whole/config.json || fail "config.json lacks learner.network"
    expect 0 "done" "$cli" train --algo spa-marl --episodes 12 --name split --runs-dir runs \
      --set env.num_agents=4 "${small[@]}"
    expect 0 "done" "$cli" train --resume runs/split --episodes 20
    cmp runs/whole/metrics/train.csv runs/split/metrics/train.csv || fail "train.csv differs after resume"
    # one actor for any n: evaluated at n = 6, the n-rules (d_arr = n) follow
    expect 0 "success_rate" "$cli" evaluate --run runs/whole --episodes 5 --set env.num_agents=6 --out e6
    grep -q '"arrival_distance": 6.0' e6/metrics.json || fail "d_arr did not follow n = 6"
    # and the networks start a run at n = 6
    expect 0 "networks from" "$cli" train --algo spa-marl --episodes 5 --name six --runs-dir runs \
      --set env.num_agents=6 --init-from runs/whole "${small[@]}"
    # other shapes are refused with both named, before anything is written
    expect 2 "learner.actor.layer0.weight" "$cli" train --algo spa-marl --episodes 5 --name bad \
      --runs-dir runs --set env.num_agents=6 --set env.neighbours=3 --set learner.network=set \
      --init-from runs/whole
    expect 2 "do not depend on the number of agents" "$cli" train --algo maddpg --episodes 5 --name bad \
      --runs-dir runs --set env.num_agents=6 --init-from runs/whole
    expect 2 "no checkpoint" "$cli" train --algo spa-marl --name bad --runs-dir runs --init-from runs/none
    expect 2 "env.neighbours" "$cli" train --algo spa-marl --name bad --runs-dir runs --set learner.network=set
    [ ! -e runs/bad ] || fail "a refused run wrote its directory"
    ;;
  matd3_resume)
    # MATD3's twin critics, delay counter and smoothing noise survive a resume exactly
    small=(--set learner.warmup_transitions=100 --set train.eval_every=5 --set train.eval_episodes=3
           --set train.save_every=5)
    expect 0 "done" "$cli" train --algo spa-matd3 --episodes 20 --name whole --runs-dir runs "${small[@]}"
    expect 0 "done" "$cli" train --algo spa-matd3 --episodes 12 --name split --runs-dir runs "${small[@]}"
    expect 0 "done" "$cli" train --resume runs/split --episodes 20
    cmp runs/whole/metrics/train.csv runs/split/metrics/train.csv || fail "train.csv differs after resume"
    cmp runs/whole/metrics/eval.csv runs/split/metrics/eval.csv || fail "eval.csv differs after resume"
    grep -q '"base": "matd3"' runs/whole/config.json || fail "config.json lacks learner.base"
    expect 2 "learner.base" "$cli" train --algo matd3 --set learner.base=maddpg --name bad --runs-dir runs
    expect 2 "learner.policy_delay" "$cli" train --algo matd3 --set learner.policy_delay=0 --name bad --runs-dir runs
    [ ! -e runs/bad ] || fail "a run directory was created for a bad learner config"
    ;;
  no_learner)
    # a build without LibTorch: what trains or loads a trained actor says so, exit 2, nothing written
    "$cli" config --print-defaults > defaults.json || fail "config --print-defaults"
    mkdir fake && cp defaults.json fake/config.json
    expect 2 "train needs the learners.*SPA_BUILD_LEARN=OFF" "$cli" train --algo spa-marl --episodes 3 --runs-dir runs
    expect 2 "run fake \(a trained policy\) needs the learners" "$cli" evaluate --run fake --episodes 3 --out o
    expect 2 "needs the learners" "$cli" render --run fake --seed 1 --out r.svg
    expect 2 "export --run needs the learners" "$cli" export --run fake --out a.pt
    expect 2 "sweep \(its runs' training\) needs the learners" "$cli" sweep --algos spa-marl --seeds 0 --out sw
    expect 2 "needs the learners" "$cli" sweep --algos spa-marl --seeds 0 --out sw --emit slurm
    expect 2 "sweep --member needs the learners" "$cli" sweep --out sw --member spa-marl-s0
    [ "$(ls -A | sort | tr '\n' ' ')" = "defaults.json fake " ] || fail "files were written: $(ls -A)"
    # and what needs none works
    expect 0 "success_rate" "$cli" evaluate --policy apf --episodes 5
    ;;
  torch_backend)
    # learner.backend = torch trains; its run evaluates, resumes and exports under either backend
    # and --init-froms a native run; a checkpoint that does not fit is refused by tensor
    expect 0 "done in" "$cli" train --algo spa-marl --episodes 30 --seed 1 --runs-dir runs --name t \
      --set learner.backend=torch --set learner.warmup_transitions=64 --set learner.batch_size=64
    grep -q '"backend": "torch"' runs/t/config.json || fail "config.json lacks learner.backend"
    expect 0 "success_rate" "$cli" evaluate --run runs/t --episodes 5 --out ev
    expect 0 "done in" "$cli" train --resume runs/t --episodes 40 --set learner.backend=native
    # the move is recorded: config.json and command.txt say native, log.txt names it, and a plain
    # --resume goes on under native
    grep -q '"backend": "native"' runs/t/config.json || fail "config.json still says torch after the move"
    grep -q -- "--set learner.backend=native" runs/t/command.txt || fail "command.txt lacks the move"
    grep -q "learner.backend native, learner.network mlp" runs/t/log.txt || fail "log.txt does not name the backend"
    expect 0 "learner.backend native" "$cli" train --resume runs/t --episodes 45
    expect 0 "done in" "$cli" train --algo spa-marl --episodes 20 --seed 2 --runs-dir runs --name n \
      --init-from runs/t --set learner.warmup_transitions=64 --set learner.batch_size=64
    expect 0 "wrote" "$cli" export --run runs/t --out a.pt
    expect 2 "learner.backend.*native" "$cli" train --algo spa-marl --episodes 3 --runs-dir runs --name bad \
      --set learner.backend=cuda
    expect 2 "learner.network.*attention" "$cli" train --algo spa-marl --episodes 3 --runs-dir runs --name bad \
      --set learner.network=transformer
    expect 2 "--set learner.actor_hidden" "$cli" train --resume runs/t --set learner.actor_hidden=[8]
    expect 2 "learner.actor.*layer0.weight.*shape" "$cli" train --algo spa-marl --episodes 3 --runs-dir runs \
      --name bad --init-from runs/t --set learner.backend=torch --set learner.actor_hidden=[8,8]
    [ ! -e runs/bad ] || fail "a refused run left a directory"
    ;;
  attention)
    # the attention critic: torch only (the native backend refuses it naming the one that has it),
    # the set network's actor (flies any n), refused without a neighbour set
    expect 0 "done in" "$cli" train --algo spa-marl --episodes 30 --seed 1 --runs-dir runs --name a \
      --set learner.backend=torch --set learner.network=attention --set env.neighbours=4 \
      --set env.num_agents=6 --set learner.warmup_transitions=64 --set learner.batch_size=32
    expect 0 "success_rate" "$cli" evaluate --run runs/a --episodes 5 --set env.num_agents=9 --out ev
    # evaluation flies the actors natively whatever the backend: --set learner.backend=native is
    # said to change nothing, not refused for the critic's network
    expect 0 "learner.backend=native: left out; a run's actors always fly on the native runtime" \
      "$cli" evaluate --run runs/a --episodes 5 --set learner.backend=native --out ev-native
    expect 0 "success_rate" "$cli" evaluate --run runs/a --episodes 5 --out ev-plain
    cmp ev-native/episodes.csv ev-plain/episodes.csv || fail "evaluate --set learner.backend=native flew otherwise"
    # BC trains no critic: attention is refused for it, before anything is written
    expect 2 "learner.network = attention with learner.algo = bc: behaviour cloning trains no critic" "$cli" train \
      --algo bc --episodes 3 --runs-dir runs --name bad --set learner.network=attention --set learner.backend=torch \
      --set env.neighbours=4
    expect 2 "learner.network = attention.*set learner.backend = torch" "$cli" train --algo spa-marl \
      --episodes 3 --runs-dir runs --name bad --set learner.network=attention --set env.neighbours=4
    expect 2 "learner.network = attention with env.neighbours = 0" "$cli" train --algo spa-marl \
      --episodes 3 --runs-dir runs --name bad --set learner.network=attention --set learner.backend=torch
    expect 2 "learner.attention_heads" "$cli" train --algo spa-marl --episodes 3 --runs-dir runs --name bad \
      --set learner.network=attention --set learner.backend=torch --set env.neighbours=4 \
      --set learner.attention_heads=5
    [ ! -e runs/bad ] || fail "a refused run left a directory"
    ;;
  no_torch)
    # a build with the learners and without LibTorch (SPA_WITH_TORCH=OFF): the native backend
    # trains, evaluates, resumes and exports ONNX; the torch backend, the attention critic and
    # the state-dict export are refused with exit 2, nothing written
    expect 0 "done in" "$cli" train --algo spa-marl --episodes 30 --seed 1 --runs-dir runs --name nat \
      --set learner.warmup_transitions=64 --set learner.batch_size=64
    expect 0 "success_rate" "$cli" evaluate --run runs/nat --episodes 5 --out ev
    expect 0 "done in" "$cli" train --resume runs/nat --episodes 40
    expect 0 "wrote" "$cli" export --run runs/nat --format onnx --out a.onnx
    expect 2 "learner.backend = torch: this build has no LibTorch" "$cli" train --algo spa-marl --episodes 3 \
      --runs-dir runs --name t --set learner.backend=torch
    expect 2 "learner.backend = torch: this build has no LibTorch" "$cli" train --resume runs/nat --episodes 50 \
      --set learner.backend=torch
    expect 2 "learner.network.*set learner.backend = torch" "$cli" train --algo spa-marl --episodes 3 \
      --runs-dir runs --name t --set learner.network=attention --set env.neighbours=4
    expect 2 "built without LibTorch" "$cli" export --run runs/nat --out a.pt
    expect 2 "learner.backend = torch: this build has no LibTorch" "$cli" sweep --algos spa-marl --seeds 0 \
      --episodes 3 --out sw --set learner.backend=torch
    [ ! -e runs/t ] && [ ! -e a.pt ] && [ ! -e sw ] || fail "a refused command wrote something"
    ;;
  bad_policy)
    expect 2 "policy" "$cli" evaluate --policy dqn --out o
    [ ! -e o ] || fail "output directory was created" ;;
  bad_flag)
    expect 2 "frobnicate" "$cli" evaluate --frobnicate
    expect 2 "subcommand" "$cli"
    # a mistyped subcommand is named, with the nearest one
    expect 2 "unknown subcommand 'trian'; did you mean 'train'\?" "$cli" trian --algo spa-marl
    expect 2 "unknown subcommand 'version'; did you mean '--version'\?" "$cli" version
    expect 2 "unknown subcommand 'frobnicate' \(subcommands: evaluate, config" "$cli" frobnicate
    no_files ;;
  env_registry)
    # the registry's second env through every torch-free command, and what it refuses
    expect 0 '"env_name": "mpe-spread"' "$cli" config --print-defaults --env mpe-spread
    grep -q '"prior": "nearest-landmark"' <<< "$last_out" || fail "mpe-spread's default prior is not nearest-landmark"
    grep -q '"num_obstacles"' <<< "$last_out" && fail "mpe-spread's defaults hold flocking's fields"
    expect 0 '"env_name": "flocking"' "$cli" config --print-defaults
    "$cli" config --print-defaults --env mpe-spread > spread.json || fail "print-defaults --env failed"
    # the document names its env: --config alone picks it
    expect 0 '"num_agents": 5' "$cli" config --config spread.json --set env.num_agents=5
    grep -q '"num_landmarks": 5' <<< "$last_out" || fail "num_landmarks does not follow num_agents"
    expect 0 "coverage_rate" "$cli" evaluate --env mpe-spread --policy assignment --episodes 50 --threads 2 --out ev
    expect 0 "coverage_rate" "$cli" evaluate --env mpe-spread --policy assignment --episodes 50 --threads 1 --out ev1
    cmp ev/episodes.csv ev1/episodes.csv || fail "1 and 2 threads differ"
    grep -q '"env_name": "mpe-spread"' ev/metrics.json || fail "metrics.json does not record the env"
    expect 0 "nearest-landmark" "$cli" evaluate --env mpe-spread --episodes 20 --out ev-default
    expect 0 "wrote" "$cli" render --env mpe-spread --policy nearest-landmark --seed 3 --out sp.svg --json sp.json
    grep -q "<svg" sp.svg && grep -q '"agent_positions"' sp.json || fail "no spread picture or trace"
    rm -rf ev ev1 ev-default sp.svg sp.json spread.json
    expect 2 "invalid --env = nope: expected flocking \| mpe-spread" "$cli" evaluate --env nope --out o
    expect 2 "env.num_obstacles: a field of env flocking, and this experiment's env is mpe-spread" \
      "$cli" evaluate --env mpe-spread --set env.num_obstacles=3 --out o
    expect 2 "expected nearest-landmark or assignment.*apf flies env flocking" \
      "$cli" evaluate --env mpe-spread --policy apf --out o
    expect 2 "invalid train.prior = apf: expected one of nearest-landmark \| assignment" \
      "$cli" evaluate --env mpe-spread --set train.prior=apf --out o
    expect 2 "invalid --preset = literal: env mpe-spread has no presets; literal is a preset of env flocking$" \
      "$cli" evaluate --env mpe-spread --preset literal --out o
    expect 2 "--env: expected one of flocking \| mpe-spread, got ''" "$cli" evaluate --env "" --out o
    # help derived from each env's entry, not flocking's alone
    expect 0 "the env's metrics: flocking's 7, mpe-spread's 4" "$cli" evaluate --help
    grep -q "seven metrics" <<< "$last_out" && fail "evaluate --help counts flocking's metrics only"
    expect 0 "default: train.episodes, env flocking: 200000; env mpe-spread: 30000" "$cli" train --help
    expect 0 "env flocking: 200000; env mpe-spread: 30000" "$cli" sweep --help
    grep -q "the env's first prior: env flocking: apf; env mpe-spread: nearest-landmark" <<< "$last_out" ||
      fail "sweep --help names the APF evaluation only"
    expect 2 "a field of env mpe-spread" "$cli" evaluate --set env.local_ratio=0.2 --out o
    expect 2 "invalid apf: a field of env flocking" "$cli" config --env mpe-spread --config <(echo '{"apf": {}}')
    expect 2 "invalid env.num_agents = 100000: expected an integer in \[1, 1024\]" "$cli" evaluate --env mpe-spread --set env.num_agents=100000 --out o
    no_files ;;
  mpe_spread_train)
    # SPA-MARL with the nearest-landmark prior on mpe-spread: train, resume, evaluate, a sweep
    expect 0 "coverage_rate" "$cli" train --env mpe-spread --algo spa-marl --episodes 300 --seed 1 --name sp \
      --set train.eval_every=100 --set eval.episodes=20
    grep -q '"env_name": "mpe-spread"' runs/sp/config.json || fail "config.json does not record the env"
    head -1 runs/sp/metrics/eval.csv | grep -q coverage_rate || fail "eval.csv lacks the env's metrics"
    expect 0 "coverage_rate" "$cli" train --resume runs/sp --episodes 400
    expect 0 "policy sp \\(30 episodes\\)" "$cli" evaluate --run runs/sp --episodes 30 --out ev
    expect 2 "the run was trained on env mpe-spread" "$cli" evaluate --run runs/sp --env flocking --out ev2
    # another env's field under --run: the run's env, which cannot be chosen again (no "--env flocking")
    expect 2 "a field of env flocking, and this run's env is mpe-spread .*a run flies only the env it was trained on\)$" \
      "$cli" evaluate --run runs/sp --set env.num_obstacles=3 --out ev2
    # --init-from a run of another env: said so, not by a tensor's shape; nothing written
    expect 2 "--init-from runs/sp: a run of env mpe-spread, and this run's env is flocking" "$cli" train \
      --algo spa-marl --episodes 3 --name from-spread --init-from runs/sp
    [ ! -e runs/from-spread ] || fail "a refused --init-from left a directory"
    # a bad value in a run's config.json is named with the file
    cp -r runs/sp bad-run && sed -i 's/"max_cycles": 25/"max_cycles": 0/' bad-run/config.json
    expect 2 "'bad-run/config.json': invalid env.max_cycles = 0" "$cli" evaluate --run bad-run --out ev2
    rm -rf bad-run
    [ ! -e ev2 ] || fail "ev2 was written"
    # the same seed, the same bits
    expect 0 "coverage_rate" "$cli" train --env mpe-spread --algo spa-marl --episodes 400 --seed 1 --name sp2 \
      --set train.eval_every=100 --set eval.episodes=20
    cmp runs/sp/metrics/eval.csv runs/sp2/metrics/eval.csv || fail "resumed and uninterrupted runs differ"
    expect 0 "nearest-landmark" "$cli" sweep --env mpe-spread --algos maddpg,spa-marl --seeds 0 --episodes 200 \
      --eval-episodes 20 --out sw --set train.eval_every=100 --set eval.episodes=10
    [ -s sw/nearest-landmark/metrics.json ] || fail "the sweep did not evaluate its env's reference policy"
    head -1 sw/aggregate.csv | grep -q coverage_rate || fail "aggregate.csv lacks the env's metrics"
    grep -q '"env": "mpe-spread"' sw/sweep.json || fail "sweep.json does not record --env"
    expect 0 "wrote" "$cli" plot sw --out fig
    grep -q "nearest-landmark policy" fig/convergence.svg || fail "no reference line in the plot"
    # --reference-line none leaves it out; --apf-line, its earlier name, still does
    for flag in --reference-line --apf-line; do
      expect 0 "wrote" "$cli" plot sw --out "fig$flag" "$flag" none
      ! grep -q "nearest-landmark policy" "fig$flag/convergence.svg" || fail "$flag none drew the reference line"
    done
    expect 2 "the trajectory figure draws env flocking" "$cli" plot sw --out fig2 --trajectory-seed 1
    expect 0 "wrote" "$cli" report sw --out rep
    grep -q "nearest-landmark policy" rep/index.html || fail "the report lacks the reference row"
    expect 0 "covered" "$cli" render --run runs/sp --seed 2 --out run.svg
    # --env on plot and report checks the runs' env; runs of two envs are not plotted together
    expect 2 "is a run of env mpe-spread, and --env is flocking" "$cli" plot sw --env flocking --out fig3
    expect 2 "is a sweep of env mpe-spread" "$cli" report sw --env flocking --out rep2
    expect 0 "success_rate" "$cli" train --algo maddpg --episodes 20 --seed 1 --name fl --set train.eval_every=10 --set eval.episodes=5
    expect 2 "plot the runs of one env together" "$cli" plot runs/sp runs/fl --out fig4
    [ ! -e fig3 ] && [ ! -e rep2 ] && [ ! -e fig4 ] || fail "a refused plot or report wrote files" ;;
  render_apf)
    expect 0 "wrote" "$cli" render --policy apf --seed 3 --out ep.svg --json ep.json
    grep -q "<svg" ep.svg || fail "not an SVG"
    grep -q '"steps"' ep.json || fail "no steps in the JSON"
    expect 2 "already exists" "$cli" render --policy apf --seed 3 --out ep.svg ;;
  train_*)
    # every --algo trains from the built-in defaults (budget cut down) and its run evaluates
    algo="${case_name#train_}"
    small=(--set learner.warmup_transitions=100 --set train.bc_episodes=4 --set train.bc_iterations=300
           --set train.bc_eval_every=100)
    # the PPO family: short rollouts of a few envs, so that 6 episodes take several updates
    case "$algo" in mappo|ippo) small=(--set ppo.num_envs=2 --set ppo.rollout_steps=40) ;; esac
    expect 0 "done" "$cli" train --algo "$algo" --episodes 6 --name r --runs-dir runs \
      --set train.eval_every=3 --set train.eval_episodes=4 "${small[@]}"
    for f in config.json command.txt log.txt metrics/train.csv metrics/eval.csv \
             checkpoints/latest.ckpt results.json; do
      [ -s "runs/r/$f" ] || fail "runs/r/$f missing or empty"
    done
    grep -q "\"algo\": \"$algo\"" runs/r/config.json || fail "config.json lacks the algo"
    grep -q -- "--algo $algo" runs/r/command.txt || fail "command.txt lacks the command"
    [ "$(wc -l < runs/r/metrics/eval.csv)" -ge 3 ] || fail "eval.csv has fewer than 2 evaluations"
    expect 0 "success_rate" "$cli" evaluate --run runs/r --episodes 10
    [ -s runs/r/eval/metrics.json ] || fail "no RUN/eval/metrics.json"
    expect 0 "wrote" "$cli" render --run runs/r --seed 1 --out ep.svg
    ;;
  ppo)
    # MAPPO and IPPO on both envs: train (the registry's columns), evaluate, resume to the same
    # bytes, export ONNX; the set network; the refusals, each with nothing written
    ppo=(--set ppo.num_envs=8 --set ppo.rollout_steps=25 --set ppo.epochs=2 --set train.eval_every=20
         --set train.eval_episodes=5)
    expect 0 "coverage_rate" "$cli" train --env mpe-spread --algo mappo --env-steps 1000 --seed 1 --name m \
      --runs-dir runs "${ppo[@]}"
    head -1 runs/m/metrics/train.csv | grep -q "policy_loss,value_loss,entropy,approx_kl" || fail "train.csv lacks PPO's columns"
    grep -q '"num_envs": 8' runs/m/config.json || fail "config.json lacks the ppo section"
    expect 0 "coverage_rate" "$cli" train --resume runs/m --env-steps 2000
    expect 0 "coverage_rate" "$cli" train --env mpe-spread --algo mappo --env-steps 2000 --seed 1 --name m2 \
      --runs-dir runs "${ppo[@]}"
    cmp runs/m/metrics/train.csv runs/m2/metrics/train.csv || fail "resumed and uninterrupted PPO runs differ"
    cmp runs/m/checkpoints/latest.ckpt runs/m2/checkpoints/latest.ckpt || fail "their checkpoints differ"
    expect 0 "coverage_rate" "$cli" evaluate --run runs/m --episodes 10 --out ev
    expect 0 "wrote" "$cli" export --run runs/m --format onnx --out m.onnx
    expect 0 "success_rate" "$cli" train --algo ippo --env-steps 2000 --seed 2 --name i --runs-dir runs "${ppo[@]}"
    expect 0 "success_rate" "$cli" train --algo mappo --env-steps 2000 --seed 2 --name s --runs-dir runs "${ppo[@]}" \
      --set env.num_agents=6 --set env.neighbours=3 --set learner.network=set
    expect 0 "success_rate" "$cli" evaluate --run runs/s --episodes 5 --set env.num_agents=9 --out ev9
    # a field the algorithm does not read, set explicitly: one warning line naming it
    expect 0 "mappo does not read learner.tau, train.prior" "$cli" train --algo mappo --env-steps 400 --name w \
      --runs-dir runs "${ppo[@]}" --set learner.tau=0.01 --set train.prior=boids
    expect 0 "maddpg does not read ppo.epochs" "$cli" train --algo maddpg --episodes 2 --name w2 --runs-dir runs \
      --set ppo.epochs=3 --set train.eval_every=0
    # refusals
    expect 2 "invalid learner.algo = \"ppo\": expected one of maddpg.*mappo \| ippo" "$cli" train --algo ppo \
      --episodes 3 --runs-dir runs --name bad
    expect 2 "ppo.minibatches = 7: expected a divisor of ppo.num_envs x ppo.rollout_steps = 200" "$cli" train \
      --algo mappo --runs-dir runs --name bad "${ppo[@]}" --set ppo.minibatches=7
    expect 2 "invalid ppo.gae_lambda = -0.5" "$cli" train --algo ippo --runs-dir runs --name bad --set ppo.gae_lambda=-0.5
    expect 2 "invalid ppo.clip = 0" "$cli" train --algo ippo --runs-dir runs --name bad --set ppo.clip=0
    expect 2 "ppo.lr_decay.*--env-steps" "$cli" train --algo mappo --runs-dir runs --name bad --set ppo.lr_decay=true
    expect 2 "learner.algo = ippo \(the ppo family\), and maddpg of the ddpg family starts only" "$cli" train --algo maddpg \
      --episodes 3 --runs-dir runs --name bad --init-from runs/i
    [ ! -e runs/bad ] || fail "a refused run left a directory"
    before="$(md5sum < runs/i/metrics/train.csv)"
    expect 2 "--set ppo.epochs" "$cli" train --resume runs/i --set ppo.epochs=3
    [ "$(md5sum < runs/i/metrics/train.csv)" = "$before" ] || fail "a refused resume wrote"
    # in a sweep and its report beside a DDPG algorithm
    expect 0 "done" "$cli" sweep --env mpe-spread --algos ippo,maddpg --seeds 0 --episodes 64 --eval-episodes 10 \
      --out sw "${ppo[@]}" --set learner.warmup_transitions=100
    [ -s sw/runs/ippo-s0/results.json ] || fail "the sweep did not train ippo"
    expect 0 "wrote" "$cli" report sw --out rep
    grep -q "ippo" rep/index.html || fail "the report lacks ippo" ;;
  resume_flags)
    # --resume says what it cannot do: a finished run, a smaller budget, flags it cannot honour
    small=(--set learner.warmup_transitions=100 --set train.eval_every=10 --set train.eval_episodes=4)
    expect 0 "done" "$cli" train --algo maddpg --episodes 30 --seed 2 --name r --runs-dir runs "${small[@]}"
    # the first progress line comes before any update: no ETA from the warm-up's rate
    grep -q "train 1/30 ep .* ETA estimating" <<< "$last_out" || fail "the first progress line gives an ETA: $last_out"
    before="$(cat runs/r/results.json runs/r/metrics/*.csv | md5sum)"
    expect 0 "runs/r is complete \(30 episodes, budget train.episodes = 30\); nothing to resume" "$cli" train --resume runs/r
    expect 0 "is complete" "$cli" train --resume runs/r --episodes 30
    [ "$(cat runs/r/results.json runs/r/metrics/*.csv | md5sum)" = "$before" ] || fail "a complete run was rewritten"
    expect 2 "--episodes 20: r has done 30 episodes already" "$cli" train --resume runs/r --episodes 20
    expect 2 "--algo is not allowed with it" "$cli" train --resume runs/r --algo spa-marl
    expect 2 "--prior, --env, --name are not allowed with it" "$cli" train --resume runs/r --prior boids --env flocking --name x
    expect 2 "--runs-dir, --force are not allowed" "$cli" train --resume runs/r --runs-dir elsewhere --force
    [ "$(cat runs/r/results.json runs/r/metrics/*.csv | md5sum)" = "$before" ] || fail "a refused resume wrote"
    expect 0 "done" "$cli" train --resume runs/r --episodes 40
    grep -q '"episodes": 40' runs/r/results.json || fail "the resumed run did not reach 40 episodes"
    # config.json now records the budget the run has, so the hint and the refusal agree with it
    expect 0 "runs/r is complete \(40 episodes, budget train.episodes = 40\); nothing to resume: give --episodes above 40 " \
      "$cli" train --resume runs/r
    expect 2 "--episodes 35: r has done 40 episodes already.*give --episodes above 40" "$cli" train --resume runs/r --episodes 35
    grep -q "train --resume runs/r --episodes 40$" runs/r/command.txt || fail "command.txt lacks the resume"
    # BC: --episodes is the prior's episodes it collects, and its log says what BC does
    expect 0 "behaviour cloning of the prior apf: 5 of its episodes, then 200 fit iterations" "$cli" train --algo bc \
      --episodes 5 --seed 1 --name bc --runs-dir runs --set train.bc_iterations=200 --set train.bc_eval_every=100 \
      --set train.eval_episodes=4
    grep -q '"bc_episodes": 5' runs/bc/config.json || fail "--episodes did not set train.bc_episodes"
    expect 2 "a BC run's episodes" "$cli" train --resume runs/bc --episodes 9
    # evaluate names the run by its directory (and the snapshot), refuses --policy beside --run,
    # and checks --seed-base as typed
    expect 0 "policy r \(5 episodes\)" "$cli" evaluate --run runs/r --episodes 5 --out ev-r
    grep -q '"policy": "r"' ev-r/metrics.json || fail "metrics.json does not name the run"
    expect 0 "policy r@latest.ckpt" "$cli" evaluate --run runs/r --checkpoint runs/r/checkpoints/latest.ckpt \
      --episodes 5 --out ev-r40
    expect 2 "--policy apf and --run runs/r name two policies" "$cli" evaluate --policy apf --run runs/r --out ev-x
    expect 2 "invalid --seed-base = abc: expected a non-negative integer" "$cli" evaluate --seed-base abc --out ev-x
    [ ! -e ev-x ] || fail "a refused evaluation wrote ev-x"
    # a pack's own lines are tagged with its algorithm, and its last line names every member
    expect 0 "\[maddpg\] a pack of 2 seeds" "$cli" train \
      --algo maddpg --seeds 3,4 --episodes 20 --name pk --runs-dir runs "${small[@]}"
    grep -q "evaluate each with: for r in runs/pk-s3 runs/pk-s4; do" <<< "$last_out" || fail "the last line omits a member"
    grep -q "eval after 10 episodes, [0-9]* updates" runs/pk-s3/log.txt || fail "an RL eval line does not count updates" ;;
  pack_train)
    # a pack of three seeds: one run directory each, each byte-identical to its --seed run
    small=(--episodes 40 --set learner.warmup_transitions=100 --set train.eval_every=10
           --set train.eval_episodes=4 --set train.save_every=15)
    expect 0 "pack of 3 seeds" "$cli" train --algo spa-marl --seeds 0,1,5 --name p --runs-dir runs "${small[@]}"
    expect 0 "done" "$cli" train --algo spa-marl --seed 5 --name alone --runs-dir runs "${small[@]}"
    for s in 0 1 5; do
      [ -s "runs/p-s$s/pack.json" ] || fail "runs/p-s$s/pack.json missing"
      grep -q "\"seed\": $s" "runs/p-s$s/config.json" || fail "runs/p-s$s/config.json has another seed"
    done
    for f in metrics/train.csv metrics/eval.csv checkpoints/latest.ckpt checkpoints/episode_000000030.ckpt; do
      cmp "runs/alone/$f" "runs/p-s5/$f" || fail "the packed seed 5 differs from its own run in $f"
    done
    ! cmp -s runs/p-s0/metrics/train.csv runs/p-s1/metrics/train.csv || fail "seeds 0 and 1 trained alike"
    # each member resumes the whole pack; a longer budget continues every seed
    expect 0 "pack of 3 seeds" "$cli" train --resume runs/p-s1 --episodes 45
    for s in 0 1 5; do
      [ "$(wc -l < "runs/p-s$s/metrics/train.csv")" -eq 46 ] || fail "runs/p-s$s did not continue"
    done
    # bad packs: nothing written
    expect 2 "twice" "$cli" train --algo maddpg --seeds 2,2 --name bad --runs-dir runs
    expect 2 "excludes|--seed" "$cli" train --algo maddpg --seed 1 --seeds 2,3 --name bad --runs-dir runs
    expect 2 "already exists" "$cli" train --algo spa-marl --seeds 5,6 --name p --runs-dir runs
    [ ! -e runs/bad-s2 ] && [ ! -e runs/p-s6 ] || fail "a refused pack wrote a run directory"
    rm -r runs/p-s0
    expect 2 "missing" "$cli" train --resume runs/p-s1
    ;;
  plot)
    # two tiny runs of two algorithms, plotted with a trajectory figure
    for a in maddpg spa-marl; do
      expect 0 "done" "$cli" train --algo "$a" --episodes 6 --name "$a" --runs-dir runs \
        --set learner.warmup_transitions=100 --set train.eval_every=2 --set train.eval_episodes=3
    done
    expect 0 "wrote" "$cli" plot runs/maddpg runs/spa-marl --out figs --trajectory-seed 3
    # evaluate --checkpoint best: of the snapshots with a periodic evaluation, the one that scored
    # highest on it (success, then reward, the later on a full tie), recomputed here from eval.csv
    expect 0 "done" "$cli" train --algo spa-marl --episodes 8 --name snap --runs-dir runs \
      --set learner.warmup_transitions=100 --set train.eval_every=2 --set train.eval_episodes=5 --set train.save_every=2
    want=$(awk -F, 'NR == 2 || ($5 > s || ($5 == s && $11 >= r)) { s = $5; r = $11; e = $1 }
                    END { printf "episode_%09d.ckpt", e }' runs/snap/metrics/eval.csv)
    expect 0 "checkpoint best: $want \(success_rate .* 4 checkpoint\(s\) compared" \
      "$cli" evaluate --run runs/snap --checkpoint best --episodes 3 --out best
    grep -q "snap@$want" best/metrics.json || fail "best/metrics.json does not name $want"
    expect 0 "checkpoint best: latest.ckpt .* 1 checkpoint\(s\) compared" \
      "$cli" evaluate --run runs/maddpg --checkpoint best --episodes 3 --out best1
    expect 0 "done" "$cli" train --algo maddpg --episodes 2 --name noeval --runs-dir runs --set train.eval_every=0
    expect 2 "invalid --checkpoint = best: the run has no periodic evaluations" "$cli" evaluate --run runs/noeval --checkpoint best --episodes 3 --out best2
    [ ! -e best2 ] || fail "a refused evaluation wrote best2"
    for f in convergence.svg success_rate.svg reward.svg curves.csv trajectory.svg; do
      [ -s "figs/$f" ] || fail "figs/$f missing"
    done
    grep -q "<svg" figs/convergence.svg || fail "not an SVG"
    grep -q "maddpg" figs/convergence.svg && grep -q "spa-marl" figs/convergence.svg || fail "legend lacks an algo"
    grep -q "^maddpg,2," figs/curves.csv || fail "curves.csv lacks maddpg at episode 2"
    if command -v rsvg-convert >/dev/null; then
      rsvg-convert -o c.png figs/convergence.svg || fail "rsvg-convert cannot read convergence.svg"
      rsvg-convert -o t.png figs/trajectory.svg || fail "rsvg-convert cannot read trajectory.svg"
    fi
    before=$(md5sum figs/convergence.svg)
    expect 2 "already exists" "$cli" plot runs/maddpg --out figs
    [ "$(md5sum figs/convergence.svg)" = "$before" ] || fail "an existing figure was overwritten"
    expect 2 "nowhere" "$cli" plot nowhere --out figs2
    [ ! -e figs2 ] || fail "output written on bad input"
    expect 2 "trajectory-seed" "$cli" plot runs/maddpg --out figs3 --trajectory-seed x
    [ ! -e figs3 ] || fail "output written on bad input"
    # runs of one algorithm with other configs are other curves, named by what differs; one
    # algorithm has one colour on every figure (plot's, report's)
    expect 0 "done" "$cli" train --algo maddpg --episodes 4 --name maddpg5 --runs-dir runs --set env.num_agents=5 \
      --set learner.warmup_transitions=100 --set train.eval_every=2 --set train.eval_episodes=3
    expect 0 "wrote" "$cli" plot runs/maddpg runs/maddpg5 runs/spa-marl --out figs4
    grep -q "^maddpg \[env.num_agents=3; train.episodes=6\],2," figs4/curves.csv &&
      grep -q "^maddpg \[env.num_agents=5; train.episodes=4\],2," figs4/curves.csv ||
      fail "the two maddpg configs were pooled: $(cut -d, -f1 figs4/curves.csv | sort -u)"
    expect 0 "wrote" "$cli" plot runs/spa-marl runs/maddpg --out figs5
    # a trajectory of runs at n = 5 and n = 3: the n = 3 actors cannot fly 5 agents, so each panel
    # plays its own run's env, said so (no shape error from the actor)
    expect 0 "env.num_agents 5 and 3.*each panel plays its own policy's env" "$cli" plot runs/maddpg5 runs/spa-marl \
      --out figs6 --trajectory-seed 3
    [ -s figs6/trajectory.svg ] || fail "no trajectory of the n = 5 and n = 3 runs"
    for a in maddpg spa-marl; do
      # the legend's line just above the algorithm's text
      c1="$(grep -B1 ">$a (n = " figs/convergence.svg | grep -o 'stroke="#[0-9A-F]*"' | head -1)"
      c2="$(grep -B1 ">$a (n = " figs5/convergence.svg | grep -o 'stroke="#[0-9A-F]*"' | head -1)"
      [ -n "$c1" ] && [ "$c1" = "$c2" ] || fail "$a's colour changes with the order of the runs: '$c1' vs '$c2'"
    done
    ;;
  isa_refusal)
    # SPA_ISA names a build of the kernels; anything else is a usage error before a file is written
    small=(--algo spa-marl --episodes 3 --runs-dir runs --set learner.warmup_transitions=100)
    expect 2 "invalid SPA_ISA = 'avx3': expected avx512, avx2 or baseline" \
      env SPA_ISA=avx3 "$cli" train "${small[@]}" --name bad
    [ ! -e runs/bad ] || fail "a run directory was created for a bad SPA_ISA"
    # unset or empty: the best build the CPU has, named in the log
    expect 0 "kernels [a-z0-9]+ \(the best this CPU runs\)" env SPA_ISA= "$cli" train "${small[@]}" --name best
    ;;
  isa_*)
    # the same seed trains to the same bytes on every build of the kernels (SPA_ISA forces one):
    # 200 episodes, past the first updates, two periodic evaluations and checkpoints. A build
    # this CPU lacks is refused by name (exit 2, nothing written) and the case is skipped (77)
    isa="${case_name#isa_}"
    small=(--algo spa-marl --seed 0 --episodes 200 --runs-dir runs --set learner.warmup_transitions=100
           --set train.eval_every=100 --set train.eval_episodes=5 --set train.save_every=100)
    out="$(SPA_ISA="$isa" "$cli" train "${small[@]}" --name "$isa" 2>&1)"
    rc=$?
    if [ "$rc" -eq 2 ] && grep -q "SPA_ISA = '$isa': this CPU lacks" <<< "$out"; then
      [ ! -e "runs/$isa" ] || fail "a refused SPA_ISA wrote a run directory"
      echo "SKIP [$case_name]: $out"
      exit 77
    fi
    [ "$rc" -eq 0 ] || fail "SPA_ISA=$isa train: exit $rc: $out"
    grep -q "kernels $isa (SPA_ISA)" "runs/$isa/log.txt" || fail "log.txt does not name the $isa kernels"
    expect 0 "kernels baseline \(SPA_ISA\)" env SPA_ISA=baseline "$cli" train "${small[@]}" --name baseline
    [ "$(wc -l < runs/baseline/metrics/eval.csv)" -eq 3 ] || fail "eval.csv should hold 2 evaluations"
    # updates ran (the updates column of the last episode's row is not 0)
    awk -F, 'NR == 1 { for (k = 1; k <= NF; ++k) if ($k == "updates") u = k } END { exit !($u > 0) }' \
      runs/baseline/metrics/train.csv || fail "no update ran"
    ckpts="$(cd runs/baseline && ls checkpoints/*.ckpt)"
    [ "$(wc -w <<< "$ckpts")" -ge 2 ] || fail "fewer than 2 checkpoints: $ckpts"
    for f in metrics/train.csv metrics/eval.csv $ckpts; do
      cmp "runs/baseline/$f" "runs/$isa/$f" || fail "SPA_ISA=$isa and SPA_ISA=baseline differ in $f"
    done
    # the PPO family likewise: rollouts, epochs, the sampling
    ppo=(--algo mappo --seed 0 --env-steps 4000 --runs-dir runs --set ppo.num_envs=8 --set ppo.rollout_steps=25
         --set train.eval_every=20 --set train.eval_episodes=5)
    expect 0 "kernels $isa \(SPA_ISA\)" env SPA_ISA="$isa" "$cli" train "${ppo[@]}" --name "ppo-$isa"
    expect 0 "kernels baseline \(SPA_ISA\)" env SPA_ISA=baseline "$cli" train "${ppo[@]}" --name ppo-baseline
    for f in metrics/train.csv metrics/eval.csv checkpoints/latest.ckpt; do
      cmp "runs/ppo-baseline/$f" "runs/ppo-$isa/$f" || fail "mappo: SPA_ISA=$isa and SPA_ISA=baseline differ in $f"
    done
    ;;
  *) fail "unknown case" ;;
esac
echo "PASS [$case_name]"
