<?xml version="1.0" encoding="utf-8"?>
<input_polylines>
<Polyline><point><x>0</x><y>0</y><z>0</z></point><point><x>500</x><y>0</y><z>0</z></point><point><x>500</x><y>400</y><z>0</z></point><point><x>0</x><y>400</y><z>0</z></point><point><x>0</x><y>0</y><z>0</z></point></Polyline>
<Polyline><point><x>0</x><y>0</y><z>20</z></point><point><x>500</x><y>0</y><z>20</z></point><point><x>500</x><y>400</y><z>20</z></point><point><x>0</x><y>400</y><z>20</z></point><point><x>0</x><y>0</y><z>20</z></point></Polyline>
<Polyline><point><x>0</x><y>0</y><z>20</z></point><point><x>500</x><y>0</y><z>20</z></point><point><x>500</x><y>0</y><z>400</z></point><point><x>0</x><y>0</y><z>400</z></point><point><x>0</x><y>0</y><z>20</z></point></Polyline>
<Polyline><point><x>0</x><y>20</y><z>20</z></point><point><x>500</x><y>20</y><z>20</z></point><point><x>500</x><y>20</y><z>400</z></point><point><x>0</x><y>20</y><z>400</z></point><point><x>0</x><y>20</y><z>20</z></point></Polyline>
<Polyline><point><x>0</x><y>20</y><z>20</z></point><point><x>0</x><y>380</y><z>20</z></point><point><x>0</x><y>380</y><z>400</z></point><point><x>0</x><y>20</y><z>400</z></point><point><x>0</x><y>20</y><z>20</z></point></Polyline>
<Polyline><point><x>20</x><y>20</y><z>20</z></point><point><x>20</x><y>380</y><z>20</z></point><point><x>20</x><y>380</y><z>400</z></point><point><x>20</x><y>20</y><z>400</z></point><point><x>20</x><y>20</y><z>20</z></point></Polyline>
<Polyline><point><x>0</x><y>380</y><z>20</z></point><point><x>500</x><y>380</y><z>20</z></point><point><x>500</x><y>380</y><z>400</z></point><point><x>0</x><y>380</y><z>400</z></point><point><x>0</x><y>380</y><z>20</z></point></Polyline>
<Polyline><point><x>0</x><y>400</y><z>20</z></point><point><x>500</x><y>400</y><z>20</z></point><point><x>500</x><y>400</y><z>400</z></point><point><x>0</x><y>400</y><z>400</z></point><point><x>0</x><y>400</y><z>20</z></point></Polyline>
<Polyline><point><x>480</x><y>20</y><z>20</z></point><point><x>480</x><y>380</y><z>20</z></point><point><x>480</x><y>380</y><z>400</z></point><point><x>480</x><y>20</y><z>400</z></point><point><x>480</x><y>20</y><z>20</z></point></Polyline>
<Polyline><point><x>500</x><y>20</y><z>20</z></point><point><x>500</x><y>380</y><z>20</z></point><point><x>500</x><y>380</y><z>400</z></point><point><x>500</x><y>20</y><z>400</z></point><point><x>500</x><y>20</y><z>20</z></point></Polyline>
</input_polylines>
