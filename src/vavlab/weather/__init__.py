"""Weather: EPW reading with validation and outdoor temperature forecasts."""

from vavlab.weather.epw import Location, Weather, WeatherFileError, read_epw
from vavlab.weather.forecast import OutdoorForecast, hour_of_year

__all__ = ["Location", "Weather", "WeatherFileError", "read_epw", "OutdoorForecast", "hour_of_year"]
