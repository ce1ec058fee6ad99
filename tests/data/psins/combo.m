% psins-combo: the plan rendered by the PSINS toolbox (trjsegment + trjsimu).
% Written by uuvgen 0.1.0 from /work/wt/psins/tests/data/psins/combo.yaml at 10 Hz, transition 4 s;
% `uuvgen generate ... --model psins` gives the same trajectory (docs/model/psins.md).
% Run it with the PSINS toolbox on the MATLAB or Octave path. It saves trjsimu's avp and
% imu (with avp0, wat, ts and t0: row k of avp is at t0 + avp(k,10)) to this file:
out = fullfile(fileparts(mfilename('fullpath')), 'combo_psins.mat');

glvs;                          % PSINS's global constants (glv) first
glv = glvf(6378137, 1/298.257223563, 7.292115e-05);  % uuvgen's Earth: WGS84 ellipsoid, Earth rate
ts = 0.1;  % trjsimu's step, s (10 Hz)
t0 = 1000;  % the plan's start time, s
% start: [pitch; roll; yaw] (rad; yaw counter-clockwise = -heading), speed along the body,
% [lat; lon; height] (rad, rad, m); heading 350 deg, depth 20 m
att0 = [0.017453292519943295; 0.03490658503988659; -6.1086523819801535];
v0 = 1.5;
pos0 = [0.7853981633974483; -0.05235987755982989; -20];
avp0 = [att0; a2mat(att0)*[0; v0; 0]; pos0];

seg = trjsegment([], 'init', v0);
% segment 1, 0-60 s: speed 2 m/s (accelerate only)
seg = trjsegment(seg, 'accelerate', 60, [], 0.008333333333333333);
% segment 2, 60-140 s: speed 2.5 m/s, yaw rate -1.5 deg/s (faster while turning to port at the start pitch)
seg = trjsegment(seg, 'accelerate', 4, [], 0.125);
seg = trjsegment(seg, 'rollleft', 4, 0.09566184305120858);
seg = trjsegment(seg, 'user', 68, [0; 0; 1.5], [-0.06543987862108347; 0; 0]);
seg = trjsegment(seg, 'rollright', 4, 0.09566184305120858);
% segment 3, 140-210 s: speed 2.5 m/s, yaw rate 2 deg/s, pitch -5 deg (diving turn to starboard)
seg = trjsegment(seg, 'headdown', 4, 1.5);
seg = trjsegment(seg, 'rollright', 4, 0.12754764920742423);
seg = trjsegment(seg, 'user', 54, [0; 0; -2], [0.08693438736305915; 0; 0]);
seg = trjsegment(seg, 'rollleft', 4, 0.12754764920742423);
seg = trjsegment(seg, 'headup', 4, 1.5);
% segment 4, 210-260 s: speed 1.8 m/s, pitch 4 deg (slower while climbing)
seg = trjsegment(seg, 'deaccelerate', 4, [], 0.175);
seg = trjsegment(seg, 'climb', 4, 0.75, [], 38);
% segment 5, 260-263 s: speed 2.2 m/s, yaw rate 1 deg/s, pitch 2 deg (shorter than its ramps)
seg = trjsegment(seg, 'accelerate', 0.5, [], 0.8000000000000003);
seg = trjsegment(seg, 'headup', 0.5, 2);
seg = trjsegment(seg, 'rollright', 0.5, 0.44897729436968564);
seg = trjsegment(seg, 'user', 0.5, [0; 0; -1], [0.03837385298056713; 0; 0]);
seg = trjsegment(seg, 'rollleft', 0.5, 0.44897729436968564);
seg = trjsegment(seg, 'headdown', 0.5, 2);
% segment 6, 263-263.2 s: speed 2.2 m/s, yaw rate 1 deg/s (too short for a ramp)
seg = trjsegment(seg, 'uniform', 0.2);
% segment 7, 263.2-363.2 s: speed 2.2 m/s, pitch 1 deg (the pitch it has)
seg = trjsegment(seg, 'uniform', 100);
% segment 8, 363.2-443.2 s: speed 2.2 m/s, yaw rate 0.319317 deg/s (turn at the start pitch)
seg = trjsegment(seg, 'rollright', 4, 0.017920826600083314);
seg = trjsegment(seg, 'user', 72, [0; 0; -0.3193167132986225], [0.012259014216501163; 0; 0]);
seg = trjsegment(seg, 'rollleft', 4, 0.017920826600083314);
% segment 9, 443.2-600 s: speed 2.2 m/s (straight)
seg = trjsegment(seg, 'uniform', 156.8);

timebar(0, 0);  % no progress window (PSINS >= 2022.11; a headless Octave has none)
trj = trjsimu(avp0, seg.wat, ts, 1);
avp = trj.avp;  imu = trj.imu;  wat = seg.wat;
save(out, 'avp', 'imu', 'avp0', 'wat', 'ts', 't0', '-v7');
fprintf('%s: %d PSINS samples over %g s\n', out, size(avp, 1), size(avp, 1)*ts);
