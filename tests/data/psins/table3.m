% table3: the plan rendered by the PSINS toolbox (trjsegment + trjsimu).
% Written by uuvgen 0.1.0 from /work/wt/psins/missions/table3.yaml at 10 Hz, transition 5 s;
% `uuvgen generate ... --model psins` gives the same trajectory (docs/model/psins.md).
% Run it with the PSINS toolbox on the MATLAB or Octave path. It saves trjsimu's avp and
% imu (with avp0, wat, ts and t0: row k of avp is at t0 + avp(k,10)) to this file:
out = fullfile(fileparts(mfilename('fullpath')), 'table3_psins.mat');

glvs;                          % PSINS's global constants (glv) first
glv = glvf(6378137, 1/298.257223563, 7.292115e-05);  % uuvgen's Earth: WGS84 ellipsoid, Earth rate
ts = 0.1;  % trjsimu's step, s (10 Hz)
t0 = 0;  % the plan's start time, s
% start: [pitch; roll; yaw] (rad; yaw counter-clockwise = -heading), speed along the body,
% [lat; lon; height] (rad, rad, m); heading 89.25 deg, depth 10 m
att0 = [0; 0; -1.557706357404939];
v0 = 0;
pos0 = [0.5346519457511789; 2.097885760897184; -10];
avp0 = [att0; a2mat(att0)*[0; v0; 0]; pos0];

seg = trjsegment([], 'init', v0);
% segment 1, 0-100 s: speed 2.5 m/s (accelerating from 0 to 2.5 m/s)
seg = trjsegment(seg, 'accelerate', 100, [], 0.025);
% segment 2, 100-300 s: speed 4 m/s (accelerating from 2.5 to 4.0 m/s)
seg = trjsegment(seg, 'accelerate', 200, [], 0.0075);
% segment 3, 300-700 s: speed 4 m/s, yaw rate 0.212878 deg/s (turn to starboard at 4.0 m/s)
seg = trjsegment(seg, 'coturnright', 390, 0.21287780886574836, [], 5);
% segment 4, 700-900 s: speed 4 m/s (straight at 4.0 m/s)
seg = trjsegment(seg, 'uniform', 200);
% segment 5, 900-1300 s: speed 4 m/s, yaw rate -0.638633 deg/s (turn to port at 4.0 m/s)
seg = trjsegment(seg, 'coturnleft', 390, 0.638633426597245, [], 5);
% segment 6, 1300-1500 s: speed 2.5 m/s (decelerating from 4.0 to 2.5 m/s)
seg = trjsegment(seg, 'deaccelerate', 200, [], 0.0075);
% segment 7, 1500-1900 s: speed 2.5 m/s, pitch -0.224083 deg (dive at 2.5 m/s)
seg = trjsegment(seg, 'descent', 5, 0.04481656453271039, [], 390);
% segment 8, 1900-2100 s: speed 2.5 m/s, pitch 0.224083 deg (climb at 2.5 m/s)
seg = trjsegment(seg, 'climb', 5, 0.04481656453271039, [], 190);
% segment 9, 2100-2500 s: speed 2.5 m/s (level at 2.5 m/s)
seg = trjsegment(seg, 'uniform', 400);
% segment 10, 2500-2700 s: speed 4 m/s (accelerating from 2.5 to 4.0 m/s)
seg = trjsegment(seg, 'accelerate', 200, [], 0.0075);
% segment 11, 2700-3200 s: speed 4 m/s, yaw rate 0.425756 deg/s (turn to starboard at 4.0 m/s)
seg = trjsegment(seg, 'coturnright', 490, 0.4257556177314967, [], 5);
% segment 12, 3200-3400 s: speed 4 m/s, pitch -0.0672248 deg (dive at 4.0 m/s)
seg = trjsegment(seg, 'descent', 5, 0.01344496935981312, [], 190);
% segment 13, 3400-3600 s: speed 2.5 m/s (decelerating from 4.0 to 2.5 m/s)
seg = trjsegment(seg, 'deaccelerate', 200, [], 0.0075);

timebar(0, 0);  % no progress window (PSINS >= 2022.11; a headless Octave has none)
trj = trjsimu(avp0, seg.wat, ts, 1);
avp = trj.avp;  imu = trj.imu;  wat = seg.wat;
save(out, 'avp', 'imu', 'avp0', 'wat', 'ts', 't0', '-v7');
fprintf('%s: %d PSINS samples over %g s\n', out, size(avp, 1), size(avp, 1)*ts);
