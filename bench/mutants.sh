#!/usr/bin/env bash
# Mutation testing of the judging code with cargo-mutants (crates.io): each group of files
# against the tests that cover it, so a mutant costs one build and one filtered run of the
# integration binary (about 20 s here). Too slow for CI: run it after changing judging code,
# then give every missed mutant a test that kills it, or a line in docs/mutants.md saying
# why it cannot change any output.
#
#   bash bench/mutants.sh [GROUP...]      (default: highlights answer split-refine)
#   MUTANTS_ARGS=--in-place bash bench/mutants.sh stats    (extra cargo-mutants options,
#                                                           split on spaces)
#   MUTANTS_TIMEOUT=120 bash bench/mutants.sh plan         (seconds a mutant's tests may
#                                                           take before it counts as a hang;
#                                                           default 60)
#
# Groups: highlights, answer (the answer and the budget), split-refine, stats, stability,
# check, fuzzy (the reftest annotations), shard (which shard owns what), merge, plan, gltf
# (the glTF reader and its checks), scene (lights and objects), library (a suite's glTF
# libraries: listing, checking, the table), pixels (the error map, of frames and of 8-bit
# images, and the 8-bit diff's pictures), heatmap (the heatmap and the composite drawn
# from an error map); `all` runs every one. The filters pick
# tests by name in the library's unit tests and the integration binary alike. Results: mutants/<group>/mutants.out/{caught,missed,timeout,unviable}.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-mutants >/dev/null || cargo install cargo-mutants --locked

group() {
    case $1 in
        highlights) files=(src/diff/highlights.rs) tests=(diff:: thresholds::) ;;
        answer)
            files=(src/study/answer.rs src/report/budget.rs)
            tests=(thresholds:: suites:: study::failures study::phong_on study::ranking study::a_sweep
                study::when_only study::a_single_case study::costs study::the_answers_table study::a_tie_of_three
                study::once_finalists study::finalists_are_the study::a_timings_intervals report::budget
                study::a_tie_in_time study::finalists_of_two study::the_tightest)
            ;;
        split-refine) files=(src/mesh/split.rs src/mesh/refine.rs) tests=(mesh:: refine::) ;;
        stats) files=(src/diff/stats.rs) tests=(diff::) ;;
        # The error map (of frames and of 8-bit images), the 8-bit diff's pictures, FLIP's map.
        pixels) files=(src/diff/error_map.rs src/pictured.rs) tests=(pictured:: diff::tests banded::the_banded banded::a_tall) ;;
        # The heatmap and the composite drawn from an error map.
        heatmap) files=(src/presentation/heatmap.rs) tests=(heatmap tall_composites runs_without_error) ;;
        stability) files=(src/stability.rs) tests=(stability::) ;;
        check) files=(src/regression.rs) tests=(check::) ;;
        fuzzy) files=(src/fuzzy.rs) tests=(fuzzy diff_gates_on_real_renders) ;;
        shard) files=(src/shard.rs) tests=(shard::tests every_case_refinement_and_plan adding_a_case_moves shard_auto_reads) ;;
        merge) files=(src/jobs/merge.rs) tests=(shard::) ;;
        # The plan's quick tests (5 s); the declared-views plan (31 s) is tried on what
        # they leave alive with `plan-views`.
        plan) files=(src/study/plan.rs) tests=(objects::the_plan objects::plan_from objects::a_plans_subdivided) ;;
        plan-views) files=(src/study/plan.rs) tests=(objects::the_plan objects::plan_from objects::a_plans_subdivided objects::a_plan_for) ;;
        library) files=(src/study/library.rs src/jobs/library.rs) tests=(library::) ;;
        gltf)
            files=(src/asset/gltf_in.rs src/asset/gltf_checks.rs src/asset/glb.rs)
            tests=(asset:: objects::gltf objects::a_glb objects::a_primitive objects::malformed objects::every_refusal
                objects::a_deep objects::the_shipped objects::strips objects::without_a_camera objects::a_textured
                objects::materials_are objects::a_mesh_of objects::a_cameras)
            ;;
        scene)
            files=(src/scene/lights.rs src/scene/objects.rs)
            tests=(scene:: lights::bad_lights lights::non_finite objects::bad_object_lists objects::materials_are objects::one_object)
            ;;
        *) echo "unknown group $1" >&2; exit 2 ;;
    esac
}

groups=("$@")
[ ${#groups[@]} -gt 0 ] || groups=(highlights answer split-refine)
[ "${groups[*]}" != all ] ||
    groups=(highlights answer split-refine stats stability check fuzzy shard merge plan gltf scene library pixels heatmap)
for g in "${groups[@]}"; do
    group "$g"
    args=()
    for f in "${files[@]}"; do args+=(--file "$f"); done
    start=$(date +%s)
    mkdir -p "mutants/$g"
    # cargo-mutants exits 2 when a mutant survives and 3 when one timed out: the counts
    # below say so. Anything else (a baseline that fails, bad options) stops the script.
    status=0
    # shellcheck disable=SC2086
    # The mutants profile builds without debuginfo (linking is most of a mutant's time), and
    # only the library's unit tests and the integration binary are built.
    cargo mutants --no-shuffle --timeout "${MUTANTS_TIMEOUT:-60}" --profile mutants ${MUTANTS_ARGS:-} -o "mutants/$g" "${args[@]}" \
        -C --lib -C --test=integration -- -- "${tests[@]}" || status=$?
    [ "$status" = 0 ] || [ "$status" = 2 ] || [ "$status" = 3 ] || exit "$status"
    out="mutants/$g/mutants.out"
    count() { if [ -f "$out/$1.txt" ]; then wc -l <"$out/$1.txt"; else echo 0; fi; }
    echo "$g: $(count caught) caught, $(count missed) missed, $(count unviable) unviable," \
        "$(count timeout) timed out in $(($(date +%s) - start)) s"
done
