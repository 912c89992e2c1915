<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="de_DE">
<context>
    <name>slabcast::ClipBoxDock</name>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="20"/>
        <source>Clip box</source>
        <translation>Clipbox</translation>
    </message>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="24"/>
        <source>Clip to box</source>
        <translation>Auf Box beschneiden</translation>
    </message>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="27"/>
        <source>Minimum</source>
        <translation>Minimum</translation>
    </message>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="28"/>
        <source>Maximum</source>
        <translation>Maximum</translation>
    </message>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="29"/>
        <source>x</source>
        <translation>x</translation>
    </message>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="29"/>
        <source>y</source>
        <translation>y</translation>
    </message>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="29"/>
        <source>z</source>
        <translation>z</translation>
    </message>
    <message>
        <location filename="../widgets/clip_box_dock.cpp" line="53"/>
        <source>Reset to data bounds</source>
        <translation>Auf Datengrenzen zurücksetzen</translation>
    </message>
</context>
<context>
    <name>slabcast::ExportFrameDialog</name>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="39"/>
        <source>%1 (lossless)</source>
        <translation>%1 (verlustfrei)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="40"/>
        <source>%1 (floats rounded to 24 bits)</source>
        <translation>%1 (Gleitkommazahlen auf 24 Bit gerundet)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="41"/>
        <source>%1 (lossy)</source>
        <translation>%1 (verlustbehaftet)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="56"/>
        <location filename="../widgets/export_frame_dialog.cpp" line="207"/>
        <source>Export Frame</source>
        <translation>Bild exportieren</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="63"/>
        <source> px</source>
        <translation> px</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="68"/>
        <source>Lock aspect</source>
        <translation>Seitenverhältnis sperren</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="74"/>
        <source>Size:</source>
        <translation>Größe:</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="80"/>
        <source>half (16-bit float)</source>
        <translation>half (16-Bit-Gleitkomma)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="81"/>
        <source>float (32-bit)</source>
        <translation>float (32 Bit)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="82"/>
        <source>Pixels:</source>
        <translation>Pixel:</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="88"/>
        <source>Compression:</source>
        <translation>Kompression:</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="89"/>
        <source>Tiled file (64 × 64 tiles)</source>
        <translation>Gekachelte Datei (64 × 64 Kacheln)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="93"/>
        <source>Level:</source>
        <translation>Stufe:</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="97"/>
        <source>CPU</source>
        <translation>CPU</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="98"/>
        <source>OpenGL (offscreen)</source>
        <translation>OpenGL (offscreen)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="99"/>
        <source>Compositor:</source>
        <translation>Compositor:</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="102"/>
        <source>frame.exr</source>
        <translation>bild.exr</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="103"/>
        <source>Browse…</source>
        <translation>Durchsuchen…</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="107"/>
        <source>File:</source>
        <translation>Datei:</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="110"/>
        <source>Export</source>
        <translation>Exportieren</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="134"/>
        <source>0 (finest)</source>
        <translation>0 (feinste)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="137"/>
        <source>0 (finest, %1 points)</source>
        <translation>0 (feinste, %1 Punkte)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="138"/>
        <source>%1 (%2 points)</source>
        <translation>%1 (%2 Punkte)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="207"/>
        <source>OpenEXR images (*.exr)</source>
        <translation>OpenEXR-Bilder (*.exr)</translation>
    </message>
    <message>
        <location filename="../widgets/export_frame_dialog.cpp" line="214"/>
        <source>%1 megapixels, %2 MiB uncompressed; rendered in tiles and streamed to the file</source>
        <translation>%1 Megapixel, %2 MiB unkomprimiert; in Kacheln gerendert und in die Datei geschrieben</translation>
    </message>
</context>
<context>
    <name>slabcast::FrameExportJob</name>
    <message>
        <location filename="../widgets/frame_export_job.cpp" line="93"/>
        <source>OpenGL was not available on the export thread (%1): exported with the CPU compositor</source>
        <translation>OpenGL war im Export-Thread nicht verfügbar (%1): mit dem CPU-Compositor exportiert</translation>
    </message>
    <message numerus="yes">
        <location filename="../widgets/frame_export_job.cpp" line="119"/>
        <source>Wrote %1 (%2 × %3, %n tile(s), %4)</source>
        <translation>
            <numerusform>%1 geschrieben (%2 × %3, %n Kachel, %4)</numerusform>
            <numerusform>%1 geschrieben (%2 × %3, %n Kacheln, %4)</numerusform>
        </translation>
    </message>
    <message>
        <location filename="../widgets/frame_export_job.cpp" line="137"/>
        <source>Exporting the frame…</source>
        <translation>Bild wird exportiert…</translation>
    </message>
    <message>
        <location filename="../widgets/frame_export_job.cpp" line="137"/>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
    <message>
        <location filename="../widgets/frame_export_job.cpp" line="139"/>
        <source>Export Frame</source>
        <translation>Bild exportieren</translation>
    </message>
    <message>
        <location filename="../widgets/frame_export_job.cpp" line="147"/>
        <source>Exporting the frame: tile %1 of %2</source>
        <translation>Bild wird exportiert: Kachel %1 von %2</translation>
    </message>
</context>
<context>
    <name>slabcast::LevelDock</name>
    <message>
        <location filename="../widgets/level_dock.cpp" line="45"/>
        <source>Hierarchy levels</source>
        <translation>Hierarchiestufen</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="50"/>
        <source>Level</source>
        <translation>Stufe</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="50"/>
        <source>Points</source>
        <translation>Punkte</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="50"/>
        <source>Frame time</source>
        <translation>Bildzeit</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="50"/>
        <source>Memory</source>
        <translation>Speicher</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="58"/>
        <source>Auto: coarser levels while navigating</source>
        <translation>Auto: gröbere Stufen während der Navigation</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="60"/>
        <source>While you navigate, draw the finest level that meets the frame-time budget; refine to the finest level once you stop.</source>
        <translation>Während der Navigation die feinste Stufe zeichnen, die das Bildzeit-Budget einhält; sobald Sie anhalten, bis zur feinsten Stufe verfeinern.</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="66"/>
        <source> ms</source>
        <translation> ms</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="67"/>
        <source>Frame-time budget:</source>
        <translation>Bildzeit-Budget:</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="71"/>
        <source>finest</source>
        <translation>feinste</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="72"/>
        <source>Auto refines up to this level once you stop, and never draws a finer one (0: the finest level).</source>
        <translation>Auto verfeinert bis zu dieser Stufe, sobald Sie anhalten, und zeichnet nie eine feinere (0: die feinste Stufe).</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="74"/>
        <source>Refine up to level:</source>
        <translation>Verfeinern bis Stufe:</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="75"/>
        <source>Lower resolution while navigating</source>
        <translation>Geringere Auflösung beim Navigieren</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="77"/>
        <source>While you navigate, draw at a half, a quarter or an eighth of the resolution when compositing at full resolution would not meet the budget; full resolution once you stop.</source>
        <translation>Beim Navigieren mit der halben, einem Viertel oder einem Achtel der Auflösung zeichnen, wenn das Zusammensetzen in voller Auflösung das Zeitbudget nicht einhielte; volle Auflösung, sobald Sie anhalten.</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="122"/>
        <location filename="../widgets/level_dock.cpp" line="140"/>
        <source>%1 ms</source>
        <translation>%1 ms</translation>
    </message>
    <message>
        <location filename="../widgets/level_dock.cpp" line="137"/>
        <source>loading...</source>
        <translation>wird geladen...</translation>
    </message>
</context>
<context>
    <name>slabcast::MainWindow</name>
    <message>
        <source>Open data or a session</source>
        <translation>Daten oder eine Sitzung öffnen</translation>
    </message>
    <message>
        <source>Volume data and sessions (*.slabh *.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy *.slabcast);;Slabcast sessions (*.slabcast);;All files (*)</source>
        <translation>Volumendaten und Sitzungen (*.slabh *.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy *.slabcast);;Slabcast-Sitzungen (*.slabcast);;Alle Dateien (*)</translation>
    </message>
    <message>
        <source>Data &amp;shape (occupancy)</source>
        <translation>Daten&amp;form (Belegung)</translation>
    </message>
    <message>
        <source>Each slab counts only the part of its depth inside the data&apos;s boundary, so that silhouettes, holes and separate parts keep their shape; off is the paper&apos;s method</source>
        <translation>Jede Schicht zählt nur den Teil ihrer Tiefe innerhalb des Randes der Daten, sodass Umrisse, Löcher und getrennte Teile ihre Form behalten; aus ist das Verfahren des Artikels</translation>
    </message>
    <message>
        <source>Data shape s&amp;urface</source>
        <translation>&amp;Rand der Datenform</translation>
    </message>
    <message>
        <source>&amp;Cells&apos; boundary, else convex hull (auto)</source>
        <translation>Rand der &amp;Zellen, sonst konvexe Hülle (automatisch)</translation>
    </message>
    <message>
        <source>The boundary of the data&apos;s cells; for a point cloud, the convex hull of its points; for a .slabh hierarchy, the surface it stores</source>
        <translation>Der Rand der Zellen der Daten; bei einer Punktwolke die konvexe Hülle ihrer Punkte; bei einer .slabh-Hierarchie die Oberfläche, die sie speichert</translation>
    </message>
    <message>
        <source>Con&amp;vex hull</source>
        <translation>K&amp;onvexe Hülle</translation>
    </message>
    <message>
        <source>The convex hull of the points, even for data with cells</source>
        <translation>Die konvexe Hülle der Punkte, auch bei Daten mit Zellen</translation>
    </message>
    <message>
        <source>Con&amp;cave hull</source>
        <translation>&amp;Konkave Hülle</translation>
    </message>
    <message>
        <source>The concave hull of the points (an alpha shape, alpha from their spacing): a point cloud&apos;s voids and notches stay empty. Computed in the background</source>
        <translation>Die konkave Hülle der Punkte (eine Alpha-Form, Alpha aus ihrem Abstand): Hohlräume und Einkerbungen einer Punktwolke bleiben leer. Wird im Hintergrund berechnet</translation>
    </message>
    <message>
        <source>Computing the concave hull ...</source>
        <translation>Die konkave Hülle wird berechnet ...</translation>
    </message>
    <message>
        <source>Computing the convex hull ...</source>
        <translation>Die konvexe Hülle wird berechnet ...</translation>
    </message>
    <message>
        <source>Cannot compute the data&apos;s surface: %1</source>
        <translation>Die Oberfläche der Daten kann nicht berechnet werden: %1</translation>
    </message>
    <message>
        <source>Data shape: %1</source>
        <translation>Datenform: %1</translation>
    </message>
    <message>
        <source>The concave hull has no tetrahedron inside (alpha below the points&apos; spacing): the data shape is off</source>
        <translation>Die konkave Hülle enthält kein Tetraeder (Alpha unter dem Abstand der Punkte): die Datenform ist aus</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="55"/>
        <location filename="../app/main_window.cpp" line="326"/>
        <location filename="../app/main_window.cpp" line="362"/>
        <location filename="../app/main_window.cpp" line="620"/>
        <location filename="../app/main_window.cpp" line="628"/>
        <location filename="../app/main_window.cpp" line="756"/>
        <location filename="../app/main_window.cpp" line="763"/>
        <location filename="../app/main_window.cpp" line="779"/>
        <location filename="../app/main_window.cpp" line="786"/>
        <location filename="../app/main_window.cpp" line="849"/>
        <location filename="../app/main_window.cpp" line="861"/>
        <location filename="../app/main_window.cpp" line="893"/>
        <location filename="../app/main_window.cpp" line="895"/>
        <source>Slabcast</source>
        <translation>Slabcast</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="202"/>
        <source>&amp;File</source>
        <translation>&amp;Datei</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="203"/>
        <source>&amp;Open...</source>
        <translation>&amp;Öffnen...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="206"/>
        <source>Open data</source>
        <translation>Daten öffnen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="211"/>
        <source>Open &amp;Demo Scene</source>
        <translation>&amp;Demoszene öffnen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="212"/>
        <source>Halos (cosmology, 200K points)</source>
        <translation>Halos (Kosmologie, 200K Punkte)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="215"/>
        <source>Marschner-Lobb (200K points)</source>
        <translation>Marschner-Lobb (200K Punkte)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="233"/>
        <source>Boundary layer (flow past a post, 200K points, hexahedra)</source>
        <translation>Grenzschicht (Umströmung eines Pfostens, 200K Punkte, Hexaeder)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="223"/>
        <source>&amp;Quit</source>
        <translation>&amp;Beenden</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="325"/>
        <source>Unknown demo scene %1</source>
        <translation>Unbekannte Demoszene %1</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="338"/>
        <source>Demo scene: %1</source>
        <translation>Demoszene: %1</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="306"/>
        <location filename="../app/main_window.cpp" line="331"/>
        <location filename="../app/main_window.cpp" line="343"/>
        <source>Still loading %1</source>
        <translation>%1 wird noch geladen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="314"/>
        <location filename="../app/main_window.cpp" line="347"/>
        <source>Loading %1 ...</source>
        <translation>%1 wird geladen ...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="360"/>
        <source>Loading failed</source>
        <translation>Laden fehlgeschlagen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="362"/>
        <source>Cannot open %1:
%2</source>
        <translation>%1 kann nicht geöffnet werden:
%2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="379"/>
        <source>%1: %2 points</source>
        <translation>%1: %2 Punkte</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="115"/>
        <source>Cannot draw: %1</source>
        <translation>Zeichnen nicht möglich: %1</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="170"/>
        <source>Level %1 | %2 points | %3 ms</source>
        <translation>Stufe %1 | %2 Punkte | %3 ms</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="188"/>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="189"/>
        <source>Stop building the hierarchy (the finest level stays shown)</source>
        <translation>Aufbau der Hierarchie abbrechen (die feinste Stufe bleibt sichtbar)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="193"/>
        <source>Save hierarchy...</source>
        <translation>Hierarchie speichern...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="194"/>
        <source>Save the levels built for this file beside it (.slabh): it then opens without building them again.</source>
        <translation>Die für diese Datei erstellten Stufen daneben speichern (.slabh): sie öffnet sich dann, ohne sie neu zu erstellen.</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="207"/>
        <location filename="../app/main_window.cpp" line="790"/>
        <source>Volume data (*.slabh *.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy);;All files (*)</source>
        <translation>Volumendaten (*.slabh *.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy);;Alle Dateien (*)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="218"/>
        <source>Open &amp;Recent</source>
        <translation>&amp;Zuletzt geöffnet</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="227"/>
        <source>&amp;Camera</source>
        <translation>&amp;Kamera</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="228"/>
        <source>Reset	R</source>
        <translation>Zurücksetzen	R</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="229"/>
        <source>Isometric	I</source>
        <translation>Isometrisch	I</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="230"/>
        <source>Orthographic / perspective	O</source>
        <translation>Orthographisch / perspektivisch	O</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="236"/>
        <source>Look along +X	X</source>
        <translation>Blick entlang +X	X</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="236"/>
        <source>Look along -X	Shift+X</source>
        <translation>Blick entlang -X	Shift+X</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="237"/>
        <source>Look along +Y	Y</source>
        <translation>Blick entlang +Y	Y</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="237"/>
        <source>Look along -Y	Shift+Y</source>
        <translation>Blick entlang -Y	Shift+Y</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="238"/>
        <source>Look along +Z	Z</source>
        <translation>Blick entlang +Z	Z</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="238"/>
        <source>Look along -Z	Shift+Z</source>
        <translation>Blick entlang -Z	Shift+Z</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="245"/>
        <source>&amp;Session</source>
        <translation>&amp;Sitzung</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="246"/>
        <source>&amp;Apply to current data...</source>
        <translation>Auf aktuelle Daten &amp;anwenden...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="247"/>
        <source>Apply session</source>
        <translation>Sitzung anwenden</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="248"/>
        <location filename="../app/main_window.cpp" line="642"/>
        <location filename="../app/main_window.cpp" line="750"/>
        <source>Slabcast sessions (*.slabcast);;All files (*)</source>
        <translation>Slabcast-Sitzungen (*.slabcast);;Alle Dateien (*)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="251"/>
        <source>Import ParaView &amp;camera (.pvcc)...</source>
        <translation>ParaView-&amp;Kamera importieren (.pvcc)...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="252"/>
        <location filename="../app/main_window.cpp" line="660"/>
        <source>Import ParaView camera</source>
        <translation>ParaView-Kamera importieren</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="253"/>
        <source>ParaView cameras (*.pvcc);;All files (*)</source>
        <translation>ParaView-Kameras (*.pvcc);;Alle Dateien (*)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="258"/>
        <source>&amp;View</source>
        <translation>&amp;Ansicht</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="262"/>
        <source>&amp;Bounding box</source>
        <translation>&amp;Begrenzungsquader</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="265"/>
        <source>Draw the data&apos;s bounding box as a wireframe</source>
        <translation>Den Begrenzungsquader der Daten als Drahtgitter zeichnen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Help</source>
        <translation>&amp;Hilfe</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Mouse and Keyboard</source>
        <translation>&amp;Maus und Tastatur</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Mouse and Keyboard</source>
        <translation>Maus und Tastatur</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;About Slabcast</source>
        <translation>Über &amp;Slabcast</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>About Slabcast</source>
        <translation>Über Slabcast</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>not started</source>
        <translation>nicht gestartet</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Save &amp;Image...</source>
        <translation>&amp;Bild speichern...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Save Image</source>
        <translation>Bild speichern</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>PNG images (*.png);;JPEG images (*.jpg)</source>
        <translation>PNG-Bilder (*.png);;JPEG-Bilder (*.jpg)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Saved %1</source>
        <translation>%1 gespeichert</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Copy Image</source>
        <translation>Bild &amp;kopieren</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>The picture is on the clipboard</source>
        <translation>Das Bild ist in der Zwischenablage</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Cannot save %1: no data is shown</source>
        <translation>Kann %1 nicht speichern: es werden keine Daten gezeigt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Cannot write %1</source>
        <translation>Kann %1 nicht schreiben</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&lt;table cellspacing=4&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Left click&lt;/b&gt;&lt;/td&gt;&lt;td&gt;read the value under the cursor (status bar)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Left drag&lt;/b&gt;&lt;/td&gt;&lt;td&gt;rotate (trackball)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Middle drag&lt;/b&gt;, &lt;b&gt;Shift+left drag&lt;/b&gt;&lt;/td&gt;&lt;td&gt;pan&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Right drag&lt;/b&gt;, &lt;b&gt;wheel&lt;/b&gt;, &lt;b&gt;pinch&lt;/b&gt;&lt;/td&gt;&lt;td&gt;zoom (right drag up: closer)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;R&lt;/b&gt;&lt;/td&gt;&lt;td&gt;reset the view&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;X&lt;/b&gt;, &lt;b&gt;Y&lt;/b&gt;, &lt;b&gt;Z&lt;/b&gt;&lt;/td&gt;&lt;td&gt;look along an axis (with Shift: from the other side)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;I&lt;/b&gt;&lt;/td&gt;&lt;td&gt;isometric view&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;O&lt;/b&gt;&lt;/td&gt;&lt;td&gt;perspective or orthographic&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Ctrl+Z&lt;/b&gt;, &lt;b&gt;Ctrl+Shift+Z&lt;/b&gt;&lt;/td&gt;&lt;td&gt;undo, redo (camera moves and edits)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Ctrl+O&lt;/b&gt;, &lt;b&gt;Ctrl+S&lt;/b&gt;&lt;/td&gt;&lt;td&gt;open data or a session, save the session&lt;/td&gt;&lt;/tr&gt;&lt;/table&gt;&lt;p&gt;Transfer function: double click adds a point (on the colour bar: a colour point), drag moves it, a right click or Delete removes it.&lt;/p&gt;</source>
        <translation>&lt;table cellspacing=4&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Linksklick&lt;/b&gt;&lt;/td&gt;&lt;td&gt;den Wert unter dem Mauszeiger lesen (Statusleiste)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Linke Maustaste ziehen&lt;/b&gt;&lt;/td&gt;&lt;td&gt;drehen (Trackball)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Mittlere Maustaste&lt;/b&gt;, &lt;b&gt;Umschalt+links ziehen&lt;/b&gt;&lt;/td&gt;&lt;td&gt;verschieben&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Rechte Maustaste ziehen&lt;/b&gt;, &lt;b&gt;Mausrad&lt;/b&gt;, &lt;b&gt;Zwei-Finger-Geste&lt;/b&gt;&lt;/td&gt;&lt;td&gt;zoomen (rechts nach oben ziehen: näher)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;R&lt;/b&gt;&lt;/td&gt;&lt;td&gt;Ansicht zurücksetzen&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;X&lt;/b&gt;, &lt;b&gt;Y&lt;/b&gt;, &lt;b&gt;Z&lt;/b&gt;&lt;/td&gt;&lt;td&gt;entlang einer Achse blicken (mit Umschalt: von der anderen Seite)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;I&lt;/b&gt;&lt;/td&gt;&lt;td&gt;isometrische Ansicht&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;O&lt;/b&gt;&lt;/td&gt;&lt;td&gt;perspektivisch oder orthografisch&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Strg+Z&lt;/b&gt;, &lt;b&gt;Strg+Umschalt+Z&lt;/b&gt;&lt;/td&gt;&lt;td&gt;rückgängig, wiederherstellen (Kamerabewegungen und Änderungen)&lt;/td&gt;&lt;/tr&gt;&lt;tr&gt;&lt;td&gt;&lt;b&gt;Strg+O&lt;/b&gt;, &lt;b&gt;Strg+S&lt;/b&gt;&lt;/td&gt;&lt;td&gt;Daten oder eine Sitzung öffnen, die Sitzung speichern&lt;/td&gt;&lt;/tr&gt;&lt;/table&gt;&lt;p&gt;Transferfunktion: Doppelklick fügt einen Punkt hinzu (auf dem Farbbalken: einen Farbpunkt), Ziehen verschiebt ihn, ein Rechtsklick oder Entf entfernt ihn.&lt;/p&gt;</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&lt;p&gt;&lt;b&gt;Slabcast %1&lt;/b&gt;&lt;/p&gt;&lt;p&gt;An interactive previewer for volume data on arbitrary meshes: the mesh&apos;s points are sliced into view-aligned slabs, each triangulated and composited, with a hierarchy of levels for navigation (after Kreylos et al., &lt;i&gt;A Multi-Resolution Interactive Previewer for Volumetric Data on Arbitrary Meshes&lt;/i&gt;).&lt;/p&gt;&lt;p&gt;Qt %2, OpenGL renderer: %3&lt;/p&gt;</source>
        <translation>&lt;p&gt;&lt;b&gt;Slabcast %1&lt;/b&gt;&lt;/p&gt;&lt;p&gt;Eine interaktive Vorschau für Volumendaten auf beliebigen Gittern: die Punkte des Gitters werden in zur Ansicht parallele Schichten geteilt, jede trianguliert und überlagert, mit einer Hierarchie von Stufen für die Navigation (nach Kreylos et al., &lt;i&gt;A Multi-Resolution Interactive Previewer for Volumetric Data on Arbitrary Meshes&lt;/i&gt;).&lt;/p&gt;&lt;p&gt;Qt %2, OpenGL-Renderer: %3&lt;/p&gt;</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Main</source>
        <translation>Hauptleiste</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Reset</source>
        <translation>Zurücksetzen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Reset the view (R)</source>
        <translation>Ansicht zurücksetzen (R)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Isometric view (I)</source>
        <translation>Isometrische Ansicht (I)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Look along +X (X)</source>
        <translation>Entlang +X blicken (X)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Look along +Y (Y)</source>
        <translation>Entlang +Y blicken (Y)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Look along +Z (Z)</source>
        <translation>Entlang +Z blicken (Z)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Orthographic or perspective projection (O)</source>
        <translation>Orthografische oder perspektivische Projektion (O)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Render settings</source>
        <translation>&amp;Darstellung</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Background</source>
        <translation>&amp;Hintergrund</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Dark (as ParaView)</source>
        <translation>&amp;Dunkel (wie ParaView)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Black</source>
        <translation>&amp;Schwarz</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Grey</source>
        <translation>&amp;Grau</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;White</source>
        <translation>&amp;Weiß</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Other colour...</source>
        <translation>&amp;Andere Farbe...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Background</source>
        <translation>Hintergrund</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Slab &amp;boundary</source>
        <translation>Schicht&amp;rand</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Nearest (default)</source>
        <translation>&amp;Nächster Wert (Standard)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Each slab covers the box&apos;s cut, with the nearest point&apos;s value at its corners</source>
        <translation>Jede Schicht deckt den Schnitt des Quaders ab, an den Ecken mit dem Wert des nächsten Punkts</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Hull</source>
        <translation>&amp;Hülle</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Each slab covers its points&apos; convex hull only (the paper&apos;s)</source>
        <translation>Jede Schicht deckt nur die konvexe Hülle ihrer Punkte ab (wie im Artikel)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Transparent</source>
        <translation>&amp;Transparent</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Each slab covers the box&apos;s cut, transparent at its corners</source>
        <translation>Jede Schicht deckt den Schnitt des Quaders ab, an den Ecken transparent</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Classification</source>
        <translation>&amp;Klassifikation</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Per &amp;fragment (default)</source>
        <translation>Pro &amp;Fragment (Standard)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Per &amp;vertex</source>
        <translation>Pro &amp;Eckpunkt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Slabs</source>
        <translation>&amp;Schichten</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>%1 (default)</source>
        <translation>%1 (Standard)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Slice into about %1 slabs (more: thinner slabs, fewer points each)</source>
        <translation>In etwa %1 Schichten teilen (mehr: dünnere Schichten mit je weniger Punkten)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>&amp;Other...</source>
        <translation>&amp;Andere...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Slabs</source>
        <translation>Schichten</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>Target slab count:</source>
        <translation>Angestrebte Zahl der Schichten:</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>No data point under the cursor</source>
        <translation>Kein Datenpunkt unter dem Mauszeiger</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>value</source>
        <translation>Wert</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>%1 = %2 at (%3, %4, %5), point %6</source>
        <translation>%1 = %2 bei (%3; %4; %5), Punkt %6</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="0"/>
        <source>%1 (transparent: nothing visible under the cursor)</source>
        <translation>%1 (transparent: unter dem Mauszeiger ist nichts sichtbar)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="285"/>
        <source>Colour &amp;legend</source>
        <translation>Farb&amp;legende</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="143"/>
        <source>Data</source>
        <translation>Daten</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="146"/>
        <source>No data</source>
        <translation>Keine Daten</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="288"/>
        <source>The field&apos;s name, the colours of the transfer function and their values, at the edge where it hides the least of the data</source>
        <translation>Name des Feldes, Farben der Transferfunktion und ihre Werte, an dem Rand, an dem sie am wenigsten Daten verdeckt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="373"/>
        <source>%1 has no points with a field to draw</source>
        <translation>%1 hat keine Punkte mit einem darstellbaren Feld</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="419"/>
        <source>Cancelling...</source>
        <translation>Wird abgebrochen...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="431"/>
        <source>Building levels...</source>
        <translation>Stufen werden aufgebaut...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="440"/>
        <source>Level %1 built: %2 points</source>
        <translation>Stufe %1 aufgebaut: %2 Punkte</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="458"/>
        <source>No hierarchy for %1: %2</source>
        <translation>Keine Hierarchie für %1: %2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="464"/>
        <source>%1: %2 levels</source>
        <translation>%1: %2 Stufen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="497"/>
        <source>Save hierarchy as %1</source>
        <translation>Hierarchie als %1 speichern</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="505"/>
        <location filename="../app/main_window.cpp" line="541"/>
        <source>Save hierarchy</source>
        <translation>Hierarchie speichern</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="505"/>
        <source>%1 exists. Replace it?</source>
        <translation>%1 existiert bereits. Ersetzen?</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="517"/>
        <source>Saving %1 ...</source>
        <translation>%1 wird gespeichert ...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="539"/>
        <source>Hierarchy not saved</source>
        <translation>Hierarchie nicht gespeichert</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="544"/>
        <source>Cannot save %1: %2</source>
        <translation>%1 kann nicht gespeichert werden: %2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="548"/>
        <source>&amp;Edit</source>
        <translation>&amp;Bearbeiten</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="549"/>
        <source>&amp;Undo</source>
        <translation>&amp;Rückgängig</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="551"/>
        <source>&amp;Redo</source>
        <translation>&amp;Wiederherstellen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="620"/>
        <source>%1[*] - Slabcast</source>
        <translation>%1[*] - Slabcast</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="629"/>
        <source>The session of %1 has unsaved changes.
Save them?</source>
        <translation>Die Sitzung von %1 hat ungespeicherte Änderungen.
Speichern?</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="639"/>
        <source>Open &amp;Session...</source>
        <translation>&amp;Sitzung öffnen...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="641"/>
        <source>Open session</source>
        <translation>Sitzung öffnen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="645"/>
        <source>&amp;Save Session</source>
        <translation>Sitzung &amp;speichern</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="646"/>
        <source>Save Session &amp;As...</source>
        <translation>Sitzung speichern &amp;unter...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="648"/>
        <source>Export &amp;Presets...</source>
        <translation>&amp;Presets exportieren...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="649"/>
        <source>Export &amp;Frame...</source>
        <translation>&amp;Bild exportieren...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="673"/>
        <source>%1 in %2 s</source>
        <translation>%1 in %2 s</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="675"/>
        <location filename="../app/main_window.cpp" line="705"/>
        <source>Export Frame</source>
        <translation>Bild exportieren</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="675"/>
        <location filename="../app/main_window.cpp" line="705"/>
        <source>Cannot export the frame:
%1</source>
        <translation>Das Bild kann nicht exportiert werden:
%1</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="729"/>
        <source>Cannot save %1:
the data shown has no file (a demo scene); open a data file first</source>
        <translation>%1 kann nicht gespeichert werden:
die angezeigten Daten haben keine Datei (eine Demoszene); öffnen Sie zuerst eine Datendatei</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="541"/>
        <location filename="../app/main_window.cpp" line="733"/>
        <source>Cannot save %1:
%2</source>
        <translation>%1 kann nicht gespeichert werden:
%2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="537"/>
        <location filename="../app/main_window.cpp" line="738"/>
        <source>Saved %1</source>
        <translation>%1 gespeichert</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="749"/>
        <source>Save session</source>
        <translation>Sitzung speichern</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="762"/>
        <source>Session not opened</source>
        <translation>Sitzung nicht geöffnet</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="766"/>
        <source>Cannot open %1 while %2 is still loading</source>
        <translation>%1 kann nicht geöffnet werden, solange %2 noch lädt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="772"/>
        <location filename="../app/main_window.cpp" line="860"/>
        <source>Cannot open session %1:
%2</source>
        <translation>Sitzung %1 kann nicht geöffnet werden:
%2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="777"/>
        <source>%1: %2 warnings</source>
        <translation>%1: %2 Warnungen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="779"/>
        <location filename="../app/main_window.cpp" line="849"/>
        <source>Session %1:
%2</source>
        <translation>Sitzung %1:
%2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="785"/>
        <source>Cannot open session %1:
its data file %2 does not exist</source>
        <translation>Sitzung %1 kann nicht geöffnet werden:
ihre Datendatei %2 existiert nicht</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="787"/>
        <source>The data file of session %1 is missing:
%2
Please locate it.</source>
        <translation>Die Datendatei der Sitzung %1 fehlt:
%2
Bitte suchen Sie sie.</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="789"/>
        <source>Where is %1?</source>
        <translation>Wo ist %1?</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="792"/>
        <source>Session %1 not opened: its data file %2 is missing</source>
        <translation>Sitzung %1 nicht geöffnet: ihre Datendatei %2 fehlt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="818"/>
        <source>the data has no field %1; showing %2</source>
        <translation>die Daten haben kein Feld %1; %2 wird angezeigt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="855"/>
        <source>No data is shown</source>
        <translation>Es werden keine Daten angezeigt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="864"/>
        <source>Apply session %1</source>
        <translation>Sitzung %1 anwenden</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="872"/>
        <source>Applied the camera and transfer function of %1</source>
        <translation>Kamera und Transferfunktion von %1 angewendet</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="877"/>
        <source>Export presets to</source>
        <translation>Presets exportieren nach</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="880"/>
        <source>ParaView</source>
        <translation>ParaView</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="880"/>
        <source>VisIt</source>
        <translation>VisIt</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="880"/>
        <source>OSPRay</source>
        <translation>OSPRay</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="881"/>
        <source>Export presets</source>
        <translation>Presets exportieren</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="881"/>
        <source>Renderer:</source>
        <translation>Renderer:</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="893"/>
        <source>Wrote:
%1</source>
        <translation>Geschrieben:
%1</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="895"/>
        <source>Cannot export presets to %1:
%2</source>
        <translation>Presets können nicht nach %1 exportiert werden:
%2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="926"/>
        <source>No recent files</source>
        <translation>Keine zuletzt geöffneten Dateien</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="928"/>
        <source>&amp;Clear list</source>
        <translation>Liste &amp;leeren</translation>
    </message>
</context>
<context>
    <name>slabcast::StatsDock</name>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="21"/>
        <source>Recent frame times; the line is 33 ms (30 frames per second)</source>
        <translation>Letzte Bildzeiten; die Linie liegt bei 33 ms (30 Bilder pro Sekunde)</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="54"/>
        <source>Level</source>
        <translation>Stufe</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="55"/>
        <source>Points</source>
        <translation>Punkte</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="56"/>
        <source>Slabs (drawn / all)</source>
        <translation>Schichten (gezeichnet / alle)</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="57"/>
        <source>Triangles drawn</source>
        <translation>Gezeichnete Dreiecke</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="58"/>
        <source>Triangles culled</source>
        <translation>Verworfene Dreiecke</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="59"/>
        <source>Transform</source>
        <translation>Transformation</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="60"/>
        <source>Slice (all workers)</source>
        <translation>Schneiden (alle Threads)</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="61"/>
        <source>Mesh (all workers)</source>
        <translation>Vernetzen (alle Threads)</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="62"/>
        <source>Cull (all workers)</source>
        <translation>Verwerfen (alle Threads)</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="63"/>
        <source>Composite</source>
        <translation>Compositing</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="64"/>
        <source>Frame</source>
        <translation>Bild</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="65"/>
        <source>Frames per second</source>
        <translation>Bilder pro Sekunde</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="66"/>
        <source>Memory (all levels)</source>
        <translation>Speicher (alle Stufen)</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="70"/>
        <source>Stats</source>
        <translation>Statistik</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="100"/>
        <source>%1 ms</source>
        <translation>%1 ms</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="103"/>
        <source>%1 / %2</source>
        <translation>%1 / %2</translation>
    </message>
    <message>
        <location filename="../widgets/stats_dock.cpp" line="109"/>
        <source>re-used</source>
        <translation>wiederverwendet</translation>
    </message>
</context>
<context>
    <name>slabcast::TfCurveScene</name>
    <message>
        <location filename="../widgets/tf_curve_scene.cpp" line="241"/>
        <source>Colour point</source>
        <translation>Farbpunkt</translation>
    </message>
    <message>
        <location filename="../widgets/tf_curve_scene.cpp" line="250"/>
        <source>New colour point</source>
        <translation>Neuer Farbpunkt</translation>
    </message>
</context>
<context>
    <name>slabcast::TransferFunctionDock</name>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="228"/>
        <source>Field %1 is constant (%2 everywhere): it draws nothing; choose another field.</source>
        <translation>Feld %1 ist konstant (überall %2): es zeichnet nichts; wählen Sie ein anderes Feld.</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="232"/>
        <source>Field %1 has no finite value: it draws nothing; choose another field.</source>
        <translation>Feld %1 hat keinen endlichen Wert: es zeichnet nichts; wählen Sie ein anderes Feld.</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="237"/>
        <source>Default scale: %1</source>
        <translation>Voreingestellte Skala: %1</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="36"/>
        <source>Cool to warm</source>
        <translation>Kalt nach warm</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="38"/>
        <source>Greyscale</source>
        <translation>Graustufen</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="39"/>
        <source>Viridis</source>
        <translation>Viridis</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="45"/>
        <source>Black body</source>
        <translation>Schwarzer Strahler</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="77"/>
        <source>Transfer function</source>
        <translation>Transferfunktion</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="83"/>
        <source>Field:</source>
        <translation>Feld:</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="92"/>
        <source>Double click: add a point (on the bar: a colour point). Drag: move. Right click or Delete: remove.</source>
        <translation>Doppelklick: Punkt hinzufügen (auf dem Balken: einen Farbpunkt). Ziehen: verschieben. Rechtsklick oder Entf: entfernen.</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="0"/>
        <source>The selected opacity point&apos;s value</source>
        <translation>Der Wert des gewählten Opazitätspunkts</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="0"/>
        <source>The selected opacity point&apos;s opacity (per unit distance)</source>
        <translation>Die Opazität des gewählten Opazitätspunkts (pro Einheitslänge)</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="0"/>
        <source>opacity</source>
        <translation>Opazität</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="0"/>
        <source>Point:</source>
        <translation>Punkt:</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="101"/>
        <source>Reset to data</source>
        <translation>Auf Daten zurücksetzen</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="106"/>
        <source>Range:</source>
        <translation>Bereich:</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="108"/>
        <source>Linear</source>
        <translation>Linear</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="109"/>
        <source>Logarithmic</source>
        <translation>Logarithmisch</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="110"/>
        <source>Scale:</source>
        <translation>Skala:</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="112"/>
        <source>Opacity 1 absorbs 63% of the light over this distance (data units)</source>
        <translation>Opazität 1 absorbiert über diese Strecke 63 % des Lichts (Dateneinheiten)</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="113"/>
        <source>Unit distance:</source>
        <translation>Einheitsdistanz:</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="116"/>
        <source>Choose a preset...</source>
        <translation>Preset wählen...</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="120"/>
        <source>Colours:</source>
        <translation>Farben:</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="164"/>
        <source>Import ParaView preset</source>
        <translation>ParaView-Preset importieren</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="165"/>
        <source>ParaView presets (*.json);;All files (*)</source>
        <translation>ParaView-Presets (*.json);;Alle Dateien (*)</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="174"/>
        <location filename="../widgets/transfer_function_dock.cpp" line="337"/>
        <location filename="../widgets/transfer_function_dock.cpp" line="355"/>
        <source>Slabcast</source>
        <translation>Slabcast</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="337"/>
        <location filename="../widgets/transfer_function_dock.cpp" line="355"/>
        <source>Cannot import %1:
%2</source>
        <translation>%1 kann nicht importiert werden:
%2</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="123"/>
        <source>Take the colours of a VisIt colour table (.ct)</source>
        <translation>Die Farben einer VisIt-Farbtabelle (.ct) übernehmen</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="169"/>
        <source>Import VisIt colour table</source>
        <translation>VisIt-Farbtabelle importieren</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="170"/>
        <source>VisIt colour tables (*.ct);;All files (*)</source>
        <translation>VisIt-Farbtabellen (*.ct);;Alle Dateien (*)</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="174"/>
        <source>Imported %1:
%2</source>
        <translation>%1 importiert:
%2</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="126"/>
        <source>Import:</source>
        <translation>Importieren:</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="118"/>
        <source>ParaView preset...</source>
        <translation>ParaView-Preset...</translation>
    </message>
    <message>
        <location filename="../widgets/transfer_function_dock.cpp" line="122"/>
        <source>VisIt table...</source>
        <translation>VisIt-Tabelle...</translation>
    </message>
</context>
<context>
    <name>slabcast::UndoCommands</name>
    <message>
        <location filename="../widgets/undo_commands.cpp" line="11"/>
        <source>Transfer function edit</source>
        <translation>Transferfunktion bearbeitet</translation>
    </message>
    <message>
        <location filename="../widgets/undo_commands.cpp" line="34"/>
        <source>Clip box change</source>
        <translation>Clipbox geändert</translation>
    </message>
    <message>
        <location filename="../widgets/undo_commands.cpp" line="56"/>
        <source>Camera move</source>
        <translation>Kamerabewegung</translation>
    </message>
</context>
<context>
    <name>slabcast::Viewport</name>
    <message>
        <location filename="../widgets/viewport.cpp" line="331"/>
        <source>OpenGL 3.3 is not available: %1</source>
        <translation>OpenGL 3.3 ist nicht verfügbar: %1</translation>
    </message>
</context>
</TS>
