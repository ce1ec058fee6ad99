% trialg-excerpt: the plan rendered by the PSINS toolbox (trjsegment + trjsimu).
% Written by uuvgen 0.1.0 from /work/wt/psins/tests/data/psins/trialg.yaml at 10 Hz, transition 10 s;
% `uuvgen generate ... --model psins` gives the same trajectory (docs/model/psins.md).
% Run it with the PSINS toolbox on the MATLAB or Octave path. It saves trjsimu's avp and
% imu (with avp0, wat, ts and t0: row k of avp is at t0 + avp(k,10)) to this file:
out = fullfile(fileparts(mfilename('fullpath')), 'trialg_psins.mat');

glvs;                          % PSINS's global constants (glv) first
glv = glvf(6378137, 1/298.257223563, 7.292115e-05);  % uuvgen's Earth: WGS84 ellipsoid, Earth rate
ts = 0.1;  % trjsimu's step, s (10 Hz)
t0 = 2000;  % the plan's start time, s
% start: [pitch; roll; yaw] (rad; yaw counter-clockwise = -heading), speed along the body,
% [lat; lon; height] (rad, rad, m); heading 75.14 deg, depth 7.377 m
att0 = [-0.0010471975511965976; 0.02307325271136504; -1.3114403999485393];
v0 = 2.55;
pos0 = [0.5348328524442737; 2.0977762064055034; -7.377];
avp0 = [att0; a2mat(att0)*[0; v0; 0]; pos0];

seg = trjsegment([], 'init', v0);
% segment 1, 0-136 s: speed 2.553 m/s, yaw rate 1.17167 deg/s, pitch -0.02007 deg
seg = trjsegment(seg, 'accelerate', 10, [], 0.00030000000000001136);
seg = trjsegment(seg, 'headup', 10, 0.003992999999999999);
seg = trjsegment(seg, 'rollright', 10, 0.030522988486305365);
seg = trjsegment(seg, 'user', 86, [0; 0; -1.171673], [0.052207702048975985; 0; 0]);
seg = trjsegment(seg, 'rollleft', 10, 0.030522988486305365);
seg = trjsegment(seg, 'headdown', 10, 0.003992999999999999);
% segment 2, 136-217 s: speed 2.5542 m/s, yaw rate 0.017172 deg/s, pitch 0.03624 deg
seg = trjsegment(seg, 'accelerate', 10, [], 0.00011999999999998679);
seg = trjsegment(seg, 'headup', 10, 0.009623999999999999);
seg = trjsegment(seg, 'rollright', 10, 0.0004475583909264386);
seg = trjsegment(seg, 'user', 31, [0; 0; -0.017172], [0.0007655138650553559; 0; 0]);
seg = trjsegment(seg, 'rollleft', 10, 0.0004475583909264386);
seg = trjsegment(seg, 'headdown', 10, 0.009623999999999999);
% segment 3, 217-288 s: speed 2.55418 m/s, yaw rate -0.001931 deg/s, pitch -1.99368 deg
seg = trjsegment(seg, 'deaccelerate', 10, [], 1.9999999999686936e-06);
seg = trjsegment(seg, 'headdown', 10, 0.193368);
seg = trjsegment(seg, 'rollleft', 10, 5.032777122319544e-05);
seg = trjsegment(seg, 'user', 21, [0; 0; 0.001931], [-8.602965285236665e-05; 0; 0]);
seg = trjsegment(seg, 'rollright', 10, 5.032777122319544e-05);
seg = trjsegment(seg, 'headup', 10, 0.193368);
% segment 4, 288-391 s: speed 2.54918 m/s, yaw rate -2.60877 deg/s, pitch -2.01061 deg
seg = trjsegment(seg, 'deaccelerate', 10, [], 0.0005000000000000337);
seg = trjsegment(seg, 'headdown', 10, 0.19506099999999998);
seg = trjsegment(seg, 'rollleft', 10, 0.06785615499723227);
seg = trjsegment(seg, 'user', 53, [0; 0; 2.608766], [-0.11599667454602924; 0; 0]);
seg = trjsegment(seg, 'rollright', 10, 0.06785615499723227);
seg = trjsegment(seg, 'headup', 10, 0.19506099999999998);
% segment 5, 391-395 s: speed 2.54963 m/s, yaw rate -2.59854 deg/s, pitch 2.0233 deg
seg = trjsegment(seg, 'accelerate', 0.6000000000000001, [], 0.0007500000000004724);
seg = trjsegment(seg, 'headup', 0.6000000000000001, 3.472166666666666);
seg = trjsegment(seg, 'rollleft', 0.6000000000000001, 1.1267037915303073);
seg = trjsegment(seg, 'user', 1, [0; 0; 2.598544], [-0.11556165653961181; 0; 0]);
seg = trjsegment(seg, 'rollright', 0.6000000000000001, 1.1267037915303073);
seg = trjsegment(seg, 'headdown', 0.6000000000000001, 3.472166666666666);
% segment 6, 395-501 s: speed 2.54882 m/s, yaw rate 2.7187 deg/s, pitch 2.25809 deg
seg = trjsegment(seg, 'deaccelerate', 10, [], 8.099999999999774e-05);
seg = trjsegment(seg, 'headup', 10, 0.23180900000000002);
seg = trjsegment(seg, 'rollright', 10, 0.07070541095566786);
seg = trjsegment(seg, 'user', 56, [0; 0; -2.718702], [0.12084836316456218; 0; 0]);
seg = trjsegment(seg, 'rollleft', 10, 0.07070541095566786);
seg = trjsegment(seg, 'headdown', 10, 0.23180900000000002);
% segment 7, 501-527 s: speed 2.55366 m/s, yaw rate 0.057052 deg/s, pitch 2.51785 deg
seg = trjsegment(seg, 'accelerate', 4.3, [], 0.0011255813953487753);
seg = trjsegment(seg, 'headup', 4.3, 0.5994999999999999);
seg = trjsegment(seg, 'rollright', 4.3, 0.003457318629579647);
seg = trjsegment(seg, 'user', 4.5, [0; 0; -0.057052], [0.0025403399468152317; 0; 0]);
seg = trjsegment(seg, 'rollleft', 4.3, 0.003457318629579647);
seg = trjsegment(seg, 'headdown', 4.3, 0.5994999999999999);
% segment 8, 527-552 s: speed 2.56476 m/s, yaw rate -0.000252 deg/s, pitch -4.37223 deg
seg = trjsegment(seg, 'accelerate', 4.1000000000000005, [], 0.002707317073170812);
seg = trjsegment(seg, 'headdown', 4.1000000000000005, 1.0517634146341461);
seg = trjsegment(seg, 'rollleft', 4.1000000000000005, 1.6085602787449342e-05);
seg = trjsegment(seg, 'user', 4.5, [0; 0; 0.000252], [-1.1247575629078587e-05; 0; 0]);
seg = trjsegment(seg, 'rollright', 4.1000000000000005, 1.6085602787449342e-05);
seg = trjsegment(seg, 'headup', 4.1000000000000005, 1.0517634146341461);
% segment 9, 552-555 s: speed 2.17209 m/s, yaw rate 0.005331 deg/s, pitch -4.30906 deg
seg = trjsegment(seg, 'deaccelerate', 0.5, [], 0.7853400000000006);
seg = trjsegment(seg, 'headdown', 0.5, 8.498119999999998);
seg = trjsegment(seg, 'rollright', 0.5, 0.0023631452629303057);
seg = trjsegment(seg, 'user', 0.5, [0; 0; -0.005331], [0.00020152758123718448; 0; 0]);
seg = trjsegment(seg, 'rollleft', 0.5, 0.0023631452629303057);
seg = trjsegment(seg, 'headup', 0.5, 8.498119999999998);
% segment 10, 555-564 s: speed 1.8563 m/s, yaw rate 0.006316 deg/s, pitch -2.27372 deg
seg = trjsegment(seg, 'deaccelerate', 1.5, [], 0.21052666666666653);
seg = trjsegment(seg, 'headdown', 1.5, 1.4758133333333332);
seg = trjsegment(seg, 'rollright', 1.5, 0.000797577605326263);
seg = trjsegment(seg, 'user', 1.5, [0; 0; -0.006316], [0.0002044681171234307; 0; 0]);
seg = trjsegment(seg, 'rollleft', 1.5, 0.000797577605326263);
seg = trjsegment(seg, 'headup', 1.5, 1.4758133333333332);
% segment 11, 564-684 s: speed 1.84213 m/s, yaw rate 0.001097 deg/s, pitch -2.30223 deg
seg = trjsegment(seg, 'deaccelerate', 10, [], 0.0014170000000000016);
seg = trjsegment(seg, 'headdown', 10, 0.224223);
seg = trjsegment(seg, 'rollright', 10, 2.062057765297219e-05);
seg = trjsegment(seg, 'user', 70, [0; 0; -0.001097], [3.5241434699996604e-05; 0; 0]);
seg = trjsegment(seg, 'rollleft', 10, 2.062057765297219e-05);
seg = trjsegment(seg, 'headup', 10, 0.224223);
% segment 12, 684-801 s: speed 1.84225 m/s, yaw rate 0.001264 deg/s, pitch 2.08832 deg
seg = trjsegment(seg, 'accelerate', 10, [], 1.1999999999989797e-05);
seg = trjsegment(seg, 'headup', 10, 0.21483199999999997);
seg = trjsegment(seg, 'rollright', 10, 2.3761265305986224e-05);
seg = trjsegment(seg, 'user', 67, [0; 0; -0.001264], [4.061481423454882e-05; 0; 0]);
seg = trjsegment(seg, 'rollleft', 10, 2.3761265305986224e-05);
seg = trjsegment(seg, 'headdown', 10, 0.21483199999999997);
% segment 13, 801-880 s: speed 1.84018 m/s, yaw rate 1.3274 deg/s, pitch 2.02683 deg
seg = trjsegment(seg, 'deaccelerate', 10, [], 0.00020700000000000162);
seg = trjsegment(seg, 'headup', 10, 0.208683);
seg = trjsegment(seg, 'rollright', 10, 0.024924799211114172);
seg = trjsegment(seg, 'user', 29, [0; 0; -1.327395], [0.04260553869062415; 0; 0]);
seg = trjsegment(seg, 'rollleft', 10, 0.024924799211114172);
seg = trjsegment(seg, 'headdown', 10, 0.208683);
% segment 14, 880-936 s: speed 1.84024 m/s, yaw rate 1.32496 deg/s, pitch -0.06057 deg
seg = trjsegment(seg, 'accelerate', 9.3, [], 6.451612903244196e-06);
seg = trjsegment(seg, 'headdown', 9.3, 6.129032258064502e-05);
seg = trjsegment(seg, 'rollright', 9.3, 0.0267526691480923);
seg = trjsegment(seg, 'user', 9.5, [0; 0; -1.324965], [0.04255552939286029; 0; 0]);
seg = trjsegment(seg, 'rollleft', 9.3, 0.0267526691480923);
seg = trjsegment(seg, 'headup', 9.3, 6.129032258064502e-05);
% segment 15, 936-1230 s: speed 1.84239 m/s, yaw rate 0.002382 deg/s, pitch -0.00471 deg
seg = trjsegment(seg, 'accelerate', 10, [], 0.00021499999999998742);
seg = trjsegment(seg, 'headup', 10, 0.005528999999999999);
seg = trjsegment(seg, 'rollright', 10, 4.478135693786364e-05);
seg = trjsegment(seg, 'user', 244, [0; 0; -0.002382], [7.659504770625748e-05; 0; 0]);
seg = trjsegment(seg, 'rollleft', 10, 4.478135693786364e-05);
seg = trjsegment(seg, 'headdown', 10, 0.005528999999999999);

timebar(0, 0);  % no progress window (PSINS >= 2022.11; a headless Octave has none)
trj = trjsimu(avp0, seg.wat, ts, 1);
avp = trj.avp;  imu = trj.imu;  wat = seg.wat;
save(out, 'avp', 'imu', 'avp0', 'wat', 'ts', 't0', '-v7');
fprintf('%s: %d PSINS samples over %g s\n', out, size(avp, 1), size(avp, 1)*ts);
