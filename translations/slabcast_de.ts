<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="de_DE">
<context>
    <name>slabcast::MainWindow</name>
    <message>
        <location filename="../app/main_window.cpp" line="22"/>
        <location filename="../app/main_window.cpp" line="55"/>
        <location filename="../app/main_window.cpp" line="88"/>
        <source>Slabcast</source>
        <translation>Slabcast</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="32"/>
        <source>&amp;File</source>
        <translation>&amp;Datei</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="33"/>
        <source>&amp;Open...</source>
        <translation>&amp;Öffnen...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="35"/>
        <source>Open data</source>
        <translation>Daten öffnen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="36"/>
        <source>Volume data (*.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy);;All files (*)</source>
        <translation>Volumendaten (*.vtu *.vts *.vtr *.vti *.pvtu *.vtk *.xyz *.bin *.csv *.txt *.msh *.hierarchy);;Alle Dateien (*)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="40"/>
        <source>Open &amp;Demo Scene</source>
        <translation>&amp;Demoszene öffnen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="41"/>
        <source>Halos (cosmology, 200K points)</source>
        <translation>Halos (Kosmologie, 200K Punkte)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="42"/>
        <source>Marschner-Lobb (200K points)</source>
        <translation>Marschner-Lobb (200K Punkte)</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="44"/>
        <source>&amp;Quit</source>
        <translation>&amp;Beenden</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="55"/>
        <source>Unknown demo scene %1</source>
        <translation>Unbekannte Demoszene %1</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="61"/>
        <source>Demo scene: %1</source>
        <translation>Demoszene: %1</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="66"/>
        <source>Still loading %1</source>
        <translation>%1 wird noch geladen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="70"/>
        <location filename="../app/main_window.cpp" line="71"/>
        <source>Loading %1 ...</source>
        <translation>%1 wird geladen ...</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="85"/>
        <source>Loading failed</source>
        <translation>Laden fehlgeschlagen</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="87"/>
        <source>No data loaded.</source>
        <translation>Keine Daten geladen.</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="88"/>
        <source>Cannot open %1:
%2</source>
        <translation>%1 kann nicht geöffnet werden:
%2</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="92"/>
        <source>%1 - Slabcast</source>
        <translation>%1 - Slabcast</translation>
    </message>
    <message>
        <location filename="../app/main_window.cpp" line="94"/>
        <source>%1: %2 points</source>
        <translation>%1: %2 Punkte</translation>
    </message>
</context>
</TS>
