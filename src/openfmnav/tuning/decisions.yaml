# Every tuned number of the agent's decisions: one entry per constant, keyed <module>.<name>
# (the module that reads it with openfmnav.tuning.tuned / tuned_int).
#   value:   exactly the literal the code used (2 and 2.0 differ: tuned() wants a float,
#            tuned_int() an int); units are in the key's name (_m metres, _deg, _px, _cells).
#   origin:  swept | fitted | paper | hand | derived
#            hand = set by looking at traces or by judgement; no sweep is recorded for it.
#   source:  one line: swept over which values on which data, fitted on what, which paper, or
#            which commit set it by hand and why (commit subjects and docs/results-history.md).
#   decides: one line, for the README's table of numbers still set by hand.
# Config keys (agent.verify_*, planner.*, ...) are not here: they are run options, documented
# in config_sections.py.

# --- foundation/backends/need_ranker.py: the offline proposer's need scores ---------------
need_ranker.quality_lead:
  value: 0.08
  origin: swept
  source: "swept 0.04, 0.06, 0.08 on the dev5 tune instructions (first committed proposal a target: 203, 204, 205 of 245); 5345387, docs/results-history.md"
  decides: "how much higher a need that asks for a quality ranks the objects that have it"
need_ranker.also_needs_discount:
  value: 0.06
  origin: swept
  source: "swept 0, 0.03, 0.06, 0.1 on the tuning halves; 0.06 kept every hit the phrases won and lost the fewest dev5 top-1 answers (9bacfe6, 7dce003 section)"
  decides: "how much less an also_needs phrase counts than its cosine similarity"
need_ranker.lexical_weight:
  value: 0.15
  origin: swept
  source: "swept 0.05, 0.1, 0.15, 0.2, 0.3 on the tuning halves; from 0.1 on top-1 rose on every set, 0.15 is the middle of that plateau (f73190c, 7dce003 section)"
  decides: "weight of the words an instruction shares with an object's phrases in its need score"
need_ranker.phrase_weight:
  value: 0.7
  origin: hand
  source: "set with the embedding proposer (67c2770); no sweep recorded"
  decides: "weight of an object's best use phrase (against its sentence) in its need score"
need_ranker.sentence_weight:
  value: 0.3
  origin: derived
  source: "1 - need_ranker.phrase_weight (written as the literal 0.3, which 1 - 0.7 is not in floating point)"
  decides: "weight of an object's whole sentence (\"A <name>.\") in its need score"

# --- foundation/backends/proposal_ranking.py: the offline proposer's ranking of a need -----
proposal_ranking.min_proposal_score:
  value: 0.35
  origin: hand
  source: "set by hand with the embedding proposer (67c2770); not swept (docs/results-history.md: a settle choice at 0.39 passes it)"
  decides: "use-phrase similarity a need-ranked object needs to be proposed at all (else top-1 only)"
proposal_ranking.score_spread:
  value: 0.2
  origin: hand
  source: "set by hand with ranked proposals (b7ce547); not swept"
  decides: "similarity gap to the best need match over which a proposal's internal score falls from 1 to 0 (a feature of the fitted acceptance model, tuning/acceptance.json)"
proposal_ranking.instrument_margin:
  value: 0.06
  origin: hand
  source: "set by hand with activity instruments (86c9e11), reused as the doers' lead (7577363); not swept"
  decides: "similarity margin by which an instrument or doer may trail a named object and still lead"
proposal_ranking.reason_uses:
  value: 3
  origin: hand
  source: "set by hand in d5b92f7 (a reason names the first three uses and the closest phrase); text only, proposals identical on the 765 dev instructions"
  decides: "how many of a need-ranked object's uses its reason lists"

# --- foundation/backends/proposal_places.py: places and appearances of a proposed thing ----
# (patient_place_lead and the third place step are EmbeddingProposeConfig.DEFERRED_SCORES in
# config_roles.py: the loader checks them against agent.proposal_commit_fraction.)
proposal_places.second_place_step:
  value: 0.75
  origin: hand
  source: "set by hand in 9728e6c (places step 1, 0.75, 0.55: the second still above the 0.6 commit fraction); not swept"
  decides: "fraction of a thing's first usual place's internal score its second place gets (a feature of the fitted acceptance model)"
proposal_places.guessed_place_lead:
  value: 0.8
  origin: hand
  source: "set by hand in 2b20f6d (a thing the vocabulary lacks: guessed places at 0.8 of a known thing's lead); not swept"
  decides: "fraction of a known thing's place lead that a guessed storage place of an unknown thing gets (internal score: a feature of the fitted acceptance model)"
proposal_places.guess_pool:
  value: 12
  origin: hand
  source: "set by hand in 2b20f6d (the storage furniture best serving 'put away the <thing>' among the 12 best-ranked); not swept"
  decides: "how many best-ranked storage entries the guessed places of an unknown thing are drawn from"
proposal_places.appearance_step:
  value: 0.95
  origin: hand
  source: "set by hand in f2928a5 (appears_as: right behind the object, above its places); not swept"
  decides: "fraction of an object's internal score that the entry it appears as (comforter -> bed) gets (a feature of the fitted acceptance model)"
proposal_places.holder_step:
  value: 0.9
  origin: hand
  source: "set by hand in bcb85fc (container places bring their furniture); not swept"
  decides: "fraction of a container place's internal score that the furniture holding it gets (a feature of the fitted acceptance model)"

# --- foundation/backends/embedding_proposer.py: what a named thing is to the activity ------
# (patient_score is EmbeddingProposeConfig.DEFERRED_SCORES["patient_score"] in config_roles.py.)
embedding_proposer.serves_too:
  value: 0.9
  origin: hand
  source: "set by hand in 42d24e6 (situation frames: 'this yoghurt has gone off, bin it' keeps the bin); 13 of 765 dev instructions changed with it, no sweep"
  decides: "plain-need score (best 1) at which a thing named in a situation frame serves the need, not a patient"

# --- foundation/backends/embedding.py: the embedding Reasoner and judge -----------------
embedding.settle_place_score:
  value: 0.5
  origin: hand
  source: "set by hand in 5345387 (a carried thing's need settles on its likeliest place); not swept"
  decides: "score of the place a settle step proposes for a carried thing (no use-phrase similarity)"
embedding.object_cos_lo:
  value: 0.5
  origin: hand
  source: "set by hand with the embedding Reasoner (67c2770) from the observed range of object-sentence cosines (about 0.4-0.9); not swept"
  decides: "object-sentence cosine mapped to an area score of 0 (with embedding.object_cos_hi at 1)"
embedding.object_cos_hi:
  value: 0.85
  origin: hand
  source: "set by hand with embedding.object_cos_lo (67c2770); not swept"
  decides: "object-sentence cosine mapped to an area score of 1"
embedding.thought_weight:
  value: 0.9
  origin: hand
  source: "set by hand with the embedding Reasoner (67c2770); not swept"
  decides: "weight of objects named only in the Reasoner's thought against the goal's own objects"
embedding.room_weight:
  value: 0.7
  origin: hand
  source: "set by hand in 1e8d27e (room co-occurrence blended with similarity: a couch and a bed serve one need in two rooms); not swept"
  decides: "weight of an area's room fit against object-sentence similarity in its score"
embedding.other_instance_fraction:
  value: 0.5
  origin: hand
  source: "set by hand in 824773b ('toilet that is not beige': below an unseen area, above most unrelated rooms); not swept"
  decides: "cap, as a fraction of unknown_area_score, on an area holding a seen instance without the goal's attribute"

# --- foundation/backends/openai_backend.py: a Reasoner reply that cannot be used ---------
openai_backend.fallback_score:
  value: 0.5
  origin: hand
  source: "set by hand with the recorded fallback (4b7bcb2): every area gets the same score, so the choice falls to distance; not swept"
  decides: "score every frontier area gets when the Reasoner's reply is unusable"

# --- agent/: which goal the agent pursues ------------------------------------------------
contracts.unreachable_radius_m:
  value: 1.0
  origin: hand
  source: "set by hand in 5862b2f (\"wider set-aside of unreachable frontiers\": frontiers come back a little moved); not swept"
  decides: "radius (m) around an unreachable frontier goal within which new frontiers are set aside"
contracts.reached_radius_m:
  value: 0.5
  origin: hand
  source: "set by hand in 5862b2f with contracts.unreachable_radius_m; not swept"
  decides: "radius (m) around a reached frontier goal within which new frontiers are set aside"
contracts.object_retry_steps:
  value: 60
  origin: hand
  source: "set by hand in c5775c8 (\"unreachable objects retried after 60 steps\": the map around it will have grown); not swept"
  decides: "steps after which an object the planner found unreachable is tried again"
state.room_fit_steps:
  value: 5
  origin: hand
  source: "set by hand in 7c149b5 (rooms): a cache interval, every step would redo the same sight lines; not swept"
  decides: "steps for which a map instance's room fit is kept before it is recomputed"
goal_choice.same_instance_m:
  value: 0.5
  origin: hand
  source: "an inline literal of the agent loop (e1522cf; blocked instances c5775c8), named here; not swept"
  decides: "distance (m) within which a map instance is the blocked one, or the current object goal"
reasoning.same_frontier_m:
  value: 0.3
  origin: hand
  source: "an inline literal of the agent loop since e1522cf, named here; not swept"
  decides: "distance (m) within which the Reasoner's chosen frontier is the current goal (kept, not re-set)"
baselines.scan_steps:
  value: 12
  origin: hand
  source: "set by hand with the FBE baseline (8af8815): one full turn at robot.turn_deg 30 (does not follow an overridden turn); not swept"
  decides: "FBE's initial scan steps; twice this many steps with no frontier and it stops"

# --- verification/: evidence per candidate object ----------------------------------------
geometry.min_expected_px:
  value: 150.0
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "expected mask pixels above which a candidate in view and not detected counts as a miss"
verifier.associate_m:
  value: 0.4
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "extra distance (m, beyond both radii) within which a detection joins a candidate"
verifier.lookalike_same_m:
  value: 0.5
  origin: hand
  source: "set by hand in 8e2b7e3 (look-alikes only at the candidate's very place), from failed sim-val-v2 episodes at the realistic profile; not swept"
  decides: "distance (m) within which a look-alike detection is at a candidate's very place"
verifier.lookalike_same_radius_share:
  value: 0.3
  origin: hand
  source: "set by hand in 8e2b7e3 with verifier.lookalike_same_m (depth noise and partial views move a mask's median); not swept"
  decides: "share of the smaller radius added to verifier.lookalike_same_m"
verifier.goal_reach_m:
  value: 1.2
  origin: hand
  source: "set by hand in 70d32ea (the agent looked at objects no candidate covered for hundreds of steps); not swept"
  decides: "distance (m, beyond a candidate's radius) within which a candidate speaks for a map object"
verifier.same_box_iou:
  value: 0.5
  origin: hand
  source: "set by hand in 9c2a5da (a dryer beside the washing machine is no confusion of it); not swept"
  decides: "box IoU above which a look-alike detection is on the same object as a goal detection"
verifier.vlm_target_no_rate:
  value: 0.1
  origin: derived
  source: "the oracle VerifyVLM's error rate (c678c4f: it says no to a target 10% of the time), so its answer is weighed as what it is"
  decides: "how often the verifier assumes a VerifyVLM says no to a true target (its no/yes log-likelihoods)"
verifier.vlm_lookalike_yes_rate:
  value: 0.3
  origin: derived
  source: "the oracle VerifyVLM's error rate (c678c4f: it says yes to a non-target 30% of the time)"
  decides: "how often the verifier assumes a VerifyVLM says yes to a look-alike (its no/yes log-likelihoods)"
verifier.llr_floor_margin:
  value: 0.5
  origin: hand
  source: "set by hand in 994de4e: a rejected target comes back after a few clear views; not swept"
  decides: "how far (log-likelihood) evidence may sink below the reject bound"
verifier.llr_ceiling_headroom:
  value: 8.0
  origin: hand
  source: "set by hand in 028ea4c (a target confirmed over many views survives a few close misses); not swept"
  decides: "how far (log-likelihood, beyond accept + look-alike weight) evidence may rise"
geometry.frame_margin_x_share:
  value: 0.1
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "share of the image width at each side where a candidate counts as out of view"
geometry.frame_margin_y_share:
  value: 0.05
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "share of the image height at top and bottom where a candidate counts as out of view"
geometry.occlusion_tolerance_m:
  value: 0.3
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "least depth (m, or the candidate's radius if larger) in front of a candidate that hides it"
verifier.position_blend:
  value: 0.3
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "share by which a new view moves a candidate's position towards its detection"
verifier.recheck_stop_share:
  value: 0.5
  origin: hand
  source: "set by hand in b65f9aa (a doubtful object after four close looks is rejected, not stopped at); not swept"
  decides: "share of the accept bound enough to stop once every close re-check is spent"
geometry.min_radius_m:
  value: 0.15
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "smallest radius (m) of a placed detection (80th percentile of its points' spread)"
geometry.max_radius_m:
  value: 1.5
  origin: hand
  source: "set by hand with the verifier (c3fed88); not swept"
  decides: "largest radius (m) of a placed detection"
belief.p_eps:
  value: 0.001
  origin: hand
  source: "set by judgement with the fitted detector model (issue #27): one view moves a log-odds by at most log(1/0.001) = 6.9, so no single view decides; not swept"
  decides: "how far the fitted model's probabilities are kept from 0 and 1"
belief.min_distance_m:
  value: 0.3
  origin: derived
  source: "the fit's data (tuning/fit_detector.py): agent poses 0.6-4.5 m from an object, masks' median depths from about 0.3 m"
  decides: "nearest distance (m) the fitted model is evaluated at (nearer is clipped)"
belief.max_distance_m:
  value: 6.0
  origin: derived
  source: "the fit's data (tuning/fit_detector.py): beyond the depth sensor's range an instance counts as at 6 m"
  decides: "farthest distance (m) the fitted model is evaluated at (farther is clipped)"
fitted.split_bound:
  value: 30.0
  origin: hand
  source: "numeric guard set with the fitted model (issue #27): far beyond any decision (P 1e-13), only keeps the log-odds finite; not swept"
  decides: "bound of a candidate's log-odds of look-alike against random false positive"

# --- planning/: the shared planner (openfmnav and FBE) -----------------------------------
collision.known_half_width_radii:
  value: 0.5
  origin: hand
  source: "named in the planner split (d4002ba) from the earlier inline literal; not swept"
  decides: "half-width (body radii) of the collision mark when the map already shows the obstacle"
collision.unseen_half_width_radii:
  value: 1.0
  origin: hand
  source: "named in the planner split (d4002ba); not swept"
  decides: "half-width (body radii) of the collision mark for an obstacle the map does not show"
collision.known_depth_cells:
  value: 2.0
  origin: hand
  source: "named in the planner split (d4002ba); not swept"
  decides: "depth (cells) of the collision mark when the map already shows the obstacle"
collision.unseen_depth_cells:
  value: 3.0
  origin: hand
  source: "named in the planner split (d4002ba); not swept"
  decides: "depth (cells) of the collision mark for an obstacle the map does not show"
controller.look_ahead_steps:
  value: 2
  origin: hand
  source: "named in the planner split (d4002ba); not swept"
  decides: "how many forward steps ahead the floor must have been seen before stepping"
field.source_inset_m:
  value: 0.1
  origin: hand
  source: "named in the planner split (d4002ba): arriving at the region's edge passes the euclidean stop test despite cell rounding; not swept"
  decides: "how far (m) inside the stop distance an object goal's region lies"
field.point_region_fraction:
  value: 0.8
  origin: hand
  source: "named in the planner split (d4002ba), for the same reason as field.source_inset_m; not swept"
  decides: "share of a point goal's reach distance its goal region covers"
field.agent_window_cells:
  value: 2
  origin: hand
  source: "named in the planner split (d4002ba); not swept"
  decides: "cells around an agent standing in an inflated cell searched for its distance"
field.path_slack_coarse_cells:
  value: 2
  origin: hand
  source: "named in the planner split (d4002ba); not swept"
  decides: "coarse cells beyond the agent's distance below which a newly blocked cell forces a new field"
field.clearance_restore_m:
  value: 0.5
  origin: hand
  source: "named in the planner split (d4002ba); not swept"
  decides: "distance (m) from where a reduced-clearance field was computed after which full clearance returns"
field.view_match_margin_m:
  value: 0.5
  origin: hand
  source: "set by hand in bd3e882 (never plan to the unseen far side of an object); not swept"
  decides: "margin (m) beyond an object's extent within which a remembered view belongs to it"
goals.point_identity_m:
  value: 0.25
  origin: hand
  source: "named in the planner split (d4002ba): a frontier's goal point drifts as the frontier grows; not swept"
  decides: "distance (m) within which a new point goal is the same goal (progress carries over)"
goals.object_identity_cells:
  value: 20.0
  origin: hand
  source: "named in the planner split (d4002ba): 1 m at 5 cm cells; not swept"
  decides: "bin size (cells) within which an object goal's centre stays the same goal"
goals.object_key_steps_per_doubling:
  value: 4
  origin: hand
  source: "named in the planner split (d4002ba): the key changes when the cell count changes by about a fifth; not swept"
  decides: "how much an object's cell count may grow before its distance field is recomputed"
goals.object_key_centre_cells:
  value: 5
  origin: hand
  source: "named in the planner split (d4002ba): a quarter metre at 5 cm cells; not swept"
  decides: "how far (cells) an object's centre may move before its distance field is recomputed"
planner.closer_m:
  value: 0.01
  origin: hand
  source: "set by hand in 573eca0 (where no step gets closer to a stop region, dev5-0007); not swept"
  decides: "least drop (m) of the distance to the goal region for a step to count as closer"
recovery.trail_loop_m:
  value: 0.1
  origin: hand
  source: "named in the planner split (d4002ba): well below a forward step; not swept"
  decides: "distance (m) to an older breadcrumb that cuts the trail there (loop erasing)"
sight.min_face_limit_deg:
  value: 5.0
  origin: hand
  source: "named in the planner split (d4002ba): only matters for a very narrow camera; not swept"
  decides: "narrowest half-cone (deg) within which the object counts as in view"

# --- language/: the rule-based instruction parser ----------------------------------------
lexicon.typo_similarity:
  value: 0.8
  origin: hand
  source: "set by hand with the instruction parser's typo fixes (15777b7); not swept"
  decides: "difflib similarity at which an unknown word is read as a vocabulary key (a typo)"
lexicon.attribute_typo_similarity:
  value: 0.85
  origin: hand
  source: "set by hand with the instruction parser's typo fixes (15777b7); not swept"
  decides: "difflib similarity at which an unknown word is read as an attribute word (a typo)"
lexicon.typo_readability_credit:
  value: 0.5
  origin: hand
  source: "set by hand with the readability confidence (15777b7): a likely typo of a household word is half readable; not swept"
  decides: "how much a likely typo counts towards an instruction's readability"
surface.readable_confidence:
  value: 0.5
  origin: hand
  source: "set by hand with the readability confidence (15777b7): text mostly in other words is not corrected into English; not swept"
  decides: "readability at which typo repair, idioms and situation frames apply"

# --- agent/constraints.py: relations of an instruction checked on the map -----------------
constraints.relation_near_m:
  value: 1.5
  origin: hand
  source: "set by judgement with the constraint checks (issue #27): adjacent or touching household objects (a lamp by the bed, a chair at the desk) leave gaps well under 0.5 m; 1.5 m allows for footprints mapped from one side only (a bed seen from its foot) and a cell or two of projection error; not swept"
  decides: "largest gap (m) between the mapped footprints of a candidate and its relation's anchor for \"the X next to the Y\""

# --- verification/remembered.py: remembered objects across goals (memory) ------------------
remembered.drop_after_views:
  value: 3
  origin: hand
  source: "set by hand with the memory rules (issue 28): more than the two views a detector may miss a present object in (verify_target_rate 0.7: 0.3^3 < 3%), few enough to forget while approaching; not swept"
  decides: "views of a remembered object's place without a detection after which it is forgotten"
constraints.same_object_m:
  value: 0.5
  origin: derived
  source: "the same distance as goal_choice.same_instance_m (an instance this near is the same one), for instances of two labels (\"towel\", \"white towel\") on a map without cells"
  decides: "distance (m) within which two labels' map instances are one object for the constraint checks and their record"

# --- mapping/relocalize.py: the scan matcher (map.relocalize, off by default) -------------
relocalize.near_evidence:
  value: 0.05
  origin: hand
  source: "set with the scan matcher (this version): about a cell from a cell one frame hit, under the 5x5 Gaussian of sigma 1 cell; checked on the simulator box room only"
  decides: "how close to mapped walls a frame's point must be for the scan matcher to score it"
