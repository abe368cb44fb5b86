if (!exists("formats")) formats = 'png'
# covgame plot: critical total delay of the equilibrium versus gamma: stable below the curve.
# Edit freely and run `gnuplot delay_chart.gp` in this directory to rebuild
# delay_chart.png (1050x780 px = 3.5in x 2.6in at 300 dpi) and delay_chart.svg.
if (!exists("formats")) formats = 'png svg'  # any of png svg pdf, e.g. gnuplot -e "formats='pdf'" delay_chart.gp
set encoding utf8
set datafile missing 'NaN'
set border lw 1.5
set tics out nomirror
set grid lc rgb '#dddddd' lw 1
set key samplen 2.5 spacing 1.1
set xlabel '{/:Italic γ} = k_p / k_s'
set ylabel 'total delay {/:Italic τ}_p + {/:Italic τ}_s'
set xrange [1:2]
set yrange [0.1:1]
set key top left

set terminal pngcairo size 1050,780 enhanced font 'DejaVu Sans,22' linewidth 2.1 pointscale 2.8125
set output 'delay_chart.png'
plot 'delay_chart.dat' using 1:2 with linespoints pt 7 ps 0.6 lw 2 lc rgb '#2c7bb6' title 'Hopf boundary (stable below)'
if (strstrt(formats, 'svg')) {
  set terminal svg size 700,520 enhanced font 'DejaVu Sans,15' linewidth 1.4 background '#ffffff'
  set output 'delay_chart.svg'
  replot
}
if (strstrt(formats, 'pdf')) {
  set terminal pdfcairo size 3.5in,2.6in enhanced font 'DejaVu Sans,7.5' linewidth 1.008 pointscale 0.675
  set output 'delay_chart.pdf'
  replot
}
set output
